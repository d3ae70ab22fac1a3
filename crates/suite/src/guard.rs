//! The one guarded call of the suite: a method's build, update, training, tables or timed
//! trajectory run with its panics caught, so that a faulty method is a recorded failure of
//! its stage and the run goes on.

use std::panic::{catch_unwind, AssertUnwindSafe};

/// `f()` with a panic caught: its value, or the panic's message (`panicked: MESSAGE`).
pub fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(panic_message)
}

/// `f()` with a panic caught and its error made a message: its value, the error's message
/// (through `cause`), or the panic's.
pub fn guarded_result<T, E>(f: impl FnOnce() -> Result<T, E>, cause: impl FnOnce(E) -> String) -> Result<T, String> {
    guarded(f)?.map_err(cause)
}

/// The message of a caught panic: `panicked: MESSAGE` when it carries text, else `panicked`.
pub fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        format!("panicked: {s}")
    } else if let Some(s) = p.downcast_ref::<String>() {
        format!("panicked: {s}")
    } else {
        "panicked".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_is_its_message_and_an_error_its_cause() {
        assert_eq!(guarded(|| 2), Ok(2));
        assert_eq!(guarded::<()>(|| panic!("deliberate")), Err("panicked: deliberate".to_owned()));
        assert_eq!(guarded::<()>(|| panic!("{}", 3)), Err("panicked: 3".to_owned()));
        assert_eq!(guarded_result(|| Err::<(), _>(4), |e| format!("error {e}")), Err("error 4".to_owned()));
    }
}
