//! `forcegen import`: a demonstration CSV from a ROS 2 bag (MCAP).

use std::path::PathBuf;

use motion::{BagOptions, WriteOptions};

use super::CmdResult;

/// Arguments of `forcegen import`.
///
/// Reads a `geometry_msgs/msg/WrenchStamped` topic (force x, y, z), a
/// `geometry_msgs/msg/PoseStamped` topic (position x, y, z) and optionally a
/// `geometry_msgs/msg/TwistStamped` topic (linear velocity) from an MCAP bag (chunks
/// uncompressed, zstd or lz4), takes the header stamps as the time base, interpolates
/// every topic linearly onto one uniform grid at --rate over the time they all cover
/// (t = 0 at its start), and writes a demonstration CSV (`t, x_…, v_…, a_…, f_…`) that
/// `forcegen fit` reads as it is. Velocities come from the twist when given (its
/// derivative gives the accelerations), otherwise from the positions (Savitzky–Golay).
/// Orientation and torque are not read, and no frame transform is applied.
#[derive(clap::Args)]
pub struct Args {
    /// The bag (`.mcap`).
    #[arg(value_name = "BAG.mcap")]
    bag: PathBuf,
    /// List the bag's topics with their types, message counts and rates, and stop.
    #[arg(long)]
    list: bool,
    /// The WrenchStamped topic.
    #[arg(long, value_name = "TOPIC", required_unless_present = "list")]
    wrench_topic: Option<String>,
    /// The PoseStamped topic.
    #[arg(long, value_name = "TOPIC", required_unless_present = "list")]
    pose_topic: Option<String>,
    /// The TwistStamped topic, if the bag has one.
    #[arg(long, value_name = "TOPIC")]
    twist_topic: Option<String>,
    /// The rate of the demonstration's grid (Hz).
    #[arg(long, value_name = "HZ", required_unless_present = "list")]
    rate: Option<f64>,
    /// The names of the three axes (the messages' x, y, z), comma-separated.
    #[arg(long, value_name = "x,y,z", value_delimiter = ',', default_value = "x,y,z")]
    axes: Vec<String>,
    /// The longest gap between two messages of a topic that is bridged, in that topic's
    /// median steps.
    #[arg(long, value_name = "STEPS", default_value_t = motion::DEFAULT_MAX_GAP_STEPS)]
    max_gap: f64,
    /// The demonstration CSV to write (replaced atomically; never the bag).
    #[arg(long, value_name = "DEMO.csv", required_unless_present = "list")]
    out: Option<PathBuf>,
}

/// Runs `forcegen import`.
pub fn run(args: Args) -> CmdResult {
    if args.list {
        return list(&args);
    }
    let (Some(wrench), Some(pose), Some(rate), Some(out)) =
        (&args.wrench_topic, &args.pose_topic, args.rate, &args.out)
    else {
        return Err("--wrench-topic, --pose-topic, --rate and --out are needed".into());
    };
    super::refuse_overwriting_inputs("--out", out, [args.bag.as_path()])?;
    let axes: [String; 3] = args.axes.clone().try_into().map_err(|a: Vec<String>| {
        format!("--axes {}: three names are needed (x, y, z of the messages)", a.join(","))
    })?;
    let mut opts = BagOptions::new(wrench, pose, rate);
    opts.twist_topic = args.twist_topic.clone();
    opts.axes = axes;
    opts.max_gap_steps = args.max_gap;
    let import = motion::import_bag(&args.bag, &opts)?;
    motion::write_demonstration(out, &import.demonstration, &WriteOptions::default())?;
    let mut text = String::new();
    let frames: Vec<&str> = import.topics.iter().map(|t| t.frame_id.as_str()).collect();
    for t in &import.topics {
        if t.gap_is_suspicious() {
            super::print_stderr(&format!(
                "forcegen: warning: {}: topic `{}`: no message for {} s after t = {} s ({:.1} \
                 median steps of {} s), bridged by linear interpolation",
                args.bag.display(),
                t.topic,
                t.largest_gap,
                t.gap_start,
                t.largest_gap / t.median_step,
                t.median_step
            ));
        }
        text.push_str(&format!(
            "{}: {} messages, {:.3} Hz (median step {} s), frame `{}`, {}–{} s\n",
            t.topic,
            t.messages,
            1.0 / t.median_step,
            t.median_step,
            t.frame_id,
            t.span.0,
            t.span.1
        ));
    }
    if frames.iter().any(|f| *f != frames[0]) {
        super::print_stderr(&format!(
            "forcegen: warning: {}: the topics are in different frames ({}); forcegen applies \
             no transform, so the force and the motion are compared axis by axis as they are",
            args.bag.display(),
            import
                .topics
                .iter()
                .map(|t| format!("{}: `{}`", t.topic, t.frame_id))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let d = &import.demonstration;
    text.push_str(&format!(
        "{} -> {}: {} samples at {rate} Hz on axes [{}]; t = 0 is header stamp {}.{:09} s \
         ({} s after the first stamp read)\n",
        args.bag.display(),
        out.display(),
        d.len(),
        d.axes().join(", "),
        import.start_stamp_ns.div_euclid(1_000_000_000),
        import.start_stamp_ns.rem_euclid(1_000_000_000),
        import.start_offset
    ));
    super::print_stdout(&text)
}

fn list(args: &Args) -> CmdResult {
    let topics = motion::list_bag_topics(&args.bag)?;
    let mut text = String::from("topic\ttype\tencoding\tmessages\trate_hz\n");
    for t in &topics {
        text.push_str(&format!(
            "{}\t{}\t{}\t{}\t{}\n",
            t.topic,
            if t.message_type.is_empty() { "-" } else { &t.message_type },
            t.encoding,
            t.messages,
            t.rate.map_or("-".to_string(), |r| format!("{r:.3}"))
        ));
    }
    super::print_stdout(&text)
}
