//! DLWR's difference span reads Eq. 9's answers from the force profile: the same figures
//! as a search of its own, and a refusal of answers that do not fit the queries.

use std::path::PathBuf;

use forcegen_bench_suite::Error;
use forcegen_bench_suite::difference_span::difference_span;
use generalize::{Cursor, Method, PolicyParams, TrainingSet};

#[test]
fn spans_from_the_profile_answers_and_refuse_answers_that_do_not_fit() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let raw: Vec<_> = (1..=3)
        .map(|k| {
            motion::read_demonstration(&root.join(format!("demo{k}.csv")), &Default::default())
        })
        .collect::<Result<_, _>>()
        .unwrap();
    let aligned =
        align::align_demonstrations(&raw, align::Reference::Index(2), &Default::default()).unwrap();
    let set = TrainingSet::new(&aligned.demonstrations, &Default::default()).unwrap();
    let policy = PolicyParams::new(Method::Dlwr).check().unwrap().fit_set(&set).unwrap();
    let desired = aligned.demonstrations[0].trajectory();
    let profile = policy.force_profile(desired).unwrap();

    for axis in 0..2 {
        // The profile's answers are those of the axis's own tracked search.
        let inputs = policy.layout().inputs(axis, desired).unwrap();
        let path = policy.axis(axis).unwrap().average_path();
        let mut cursor = Cursor::default();
        let own: Vec<usize> =
            (0..inputs.rows).map(|r| path.nearest_tracked(inputs.row(r), &mut cursor)).collect();
        assert_eq!(profile.nearest[axis], own);

        let span = difference_span(&policy, &set, axis, desired, &own).unwrap().unwrap();
        assert_eq!(span.queries, desired.len());
        assert_eq!(span.rank_counts.iter().sum::<usize>(), desired.len());

        let short = difference_span(&policy, &set, axis, desired, &own[1..]);
        assert!(
            matches!(short, Err(Error::NearestAnswers { axis: a, expected, found })
                if a == axis && expected == own.len() && found == own.len() - 1),
            "{short:?}"
        );
        let mut past = own.clone();
        past[7] = set.n;
        let err = difference_span(&policy, &set, axis, desired, &past).unwrap_err();
        assert!(err.to_string().contains("past the end of the average path"), "{err}");
    }
}
