//! Interim: whether a regress model has an active receptive field at a query.

use regress::{LWR_MIN_WEIGHT, LwprModel, LwrModel, Predict};

pub(crate) struct Prediction {
    pub(crate) value: f64,
    pub(crate) supported: bool,
}

pub(crate) trait Evaluate {
    fn evaluate(&self, x: &[f64]) -> Prediction;
}

impl Evaluate for LwrModel {
    fn evaluate(&self, x: &[f64]) -> Prediction {
        Prediction { value: self.predict(x), supported: self.max_weight(x) >= LWR_MIN_WEIGHT }
    }
}

impl Evaluate for LwprModel {
    fn evaluate(&self, x: &[f64]) -> Prediction {
        let (value, conf) = self.predict_with_confidence(x);
        Prediction { value, supported: conf.is_finite() }
    }
}
