//! Why a simulation stopped early. Indices, not names: the caller maps them.

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("state {state} became {value} at t = {t}")]
    NonFiniteState { state: usize, value: f64, t: f64 },
    #[error("the derivative of state {state} became {value} at t = {t}")]
    NonFiniteDerivative { state: usize, value: f64, t: f64 },
    #[error("output {output} became {value} at t = {t}")]
    NonFiniteOutput { output: usize, value: f64, t: f64 },
    /// `state`: the one changing fastest against its tolerance (|ẋ|/(atol + rtol·|x|))
    /// where the run stopped, the likely culprit of a blow-up.
    #[error("step size underflow (h = {h:e}) at t = {t}")]
    StepSizeUnderflow {
        t: f64,
        h: f64,
        state: Option<usize>,
    },
    #[error(
        "guard {root} chatters at t = {t} ({count} events in {window:e} s) and no sliding motion exists"
    )]
    Chattering {
        root: usize,
        t: f64,
        count: u64,
        window: f64,
    },
    /// Zeno behaviour: the guard's events converge on `at` (intervals shrinking
    /// geometrically) and no sliding motion continues the run past it.
    #[error(
        "guard {root} chatters at t = {t} ({count} events with shrinking intervals accumulate at t = {at}) and no sliding motion exists"
    )]
    Accumulation {
        root: usize,
        t: f64,
        count: u64,
        at: f64,
    },
    #[error("Newton iteration failed to converge at t = {t}")]
    NewtonFailure { t: f64 },
    #[error("the stiff solver's iteration matrix is singular at t = {t}")]
    SingularMatrix { t: f64 },
    #[error("maximum number of steps ({max_steps}) reached at t = {t}")]
    MaxSteps { t: f64, max_steps: u64 },
    #[error("time limit reached at t = {t}")]
    Timeout { t: f64 },
    #[error("interrupted at t = {t}")]
    Cancelled { t: f64 },
    /// Reported by the model itself (e.g. an interpreter's Newton block, a domain error).
    #[error("{message} at t = {t}")]
    Model { t: f64, message: String },
}

impl SimError {
    /// The simulated time at which the run stopped.
    pub fn time(&self) -> f64 {
        match self {
            SimError::NonFiniteState { t, .. }
            | SimError::NonFiniteDerivative { t, .. }
            | SimError::NonFiniteOutput { t, .. }
            | SimError::StepSizeUnderflow { t, .. }
            | SimError::Chattering { t, .. }
            | SimError::Accumulation { t, .. }
            | SimError::NewtonFailure { t }
            | SimError::SingularMatrix { t }
            | SimError::MaxSteps { t, .. }
            | SimError::Timeout { t }
            | SimError::Cancelled { t }
            | SimError::Model { t, .. } => *t,
        }
    }
}
