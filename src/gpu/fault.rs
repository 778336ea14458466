//! Fault injection, for testing the error paths that a healthy driver never takes:
//! `VKSHADE_FAULT=CALL:RESULT[@N]` makes the N-th call (default: the first and every later one)
//! of `vkQueueSubmit2`, `vkAllocateMemory` or `vkWaitForFences` fail with `device-lost`,
//! `out-of-device-memory`, `out-of-host-memory` or (`vkWaitForFences` only) `timeout`, without
//! reaching the driver. The variable is read once per process.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU32, Ordering};

use ash::vk;

/// The calls that can be made to fail.
pub const CALLS: [&str; 3] = ["vkQueueSubmit2", "vkAllocateMemory", "vkWaitForFences"];

/// The variable's name.
pub const VARIABLE: &str = "VKSHADE_FAULT";

#[derive(Debug)]
struct Fault {
    call: &'static str,
    result: vk::Result,
    /// Fail from this call on (1-based).
    from: u32,
    seen: AtomicU32,
}

/// `CALL:RESULT[@N]` → the fault, or why the text is not one.
fn parse(spec: &str) -> Result<Fault, String> {
    let (call, rest) = spec
        .split_once(':')
        .ok_or_else(|| format!("{VARIABLE}={spec:?}: expected CALL:RESULT[@N]"))?;
    let call = CALLS
        .into_iter()
        .find(|c| *c == call.trim())
        .ok_or_else(|| {
            format!(
                "{VARIABLE}={spec:?}: unknown call {call:?} (known: {})",
                CALLS.join(", ")
            )
        })?;
    let (result, from) = match rest.split_once('@') {
        Some((result, n)) => {
            let n = n
                .trim()
                .parse::<u32>()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| format!("{VARIABLE}={spec:?}: @N needs a whole number ≥ 1"))?;
            (result, n)
        }
        None => (rest, 1),
    };
    let result = match result.trim() {
        "device-lost" => vk::Result::ERROR_DEVICE_LOST,
        "out-of-device-memory" => vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
        "out-of-host-memory" => vk::Result::ERROR_OUT_OF_HOST_MEMORY,
        "timeout" if call == "vkWaitForFences" => vk::Result::TIMEOUT,
        other => {
            return Err(format!(
                "{VARIABLE}={spec:?}: unknown result {other:?} (known: device-lost, \
                 out-of-device-memory, out-of-host-memory, and timeout for vkWaitForFences)"
            ));
        }
    };
    Ok(Fault {
        call,
        result,
        from,
        seen: AtomicU32::new(0),
    })
}

fn configured() -> &'static Result<Option<Fault>, String> {
    static FAULT: OnceLock<Result<Option<Fault>, String>> = OnceLock::new();
    FAULT.get_or_init(|| match std::env::var(VARIABLE) {
        Ok(spec) if !spec.trim().is_empty() => parse(&spec).map(Some),
        _ => Ok(None),
    })
}

/// Why `VKSHADE_FAULT` is malformed, if it is (checked when the instance is created).
pub(crate) fn configuration_error() -> Option<String> {
    configured().as_ref().err().cloned()
}

/// Consulted just before `call` reaches the driver: the injected result, if this call fails.
pub(crate) fn check(call: &'static str) -> Result<(), vk::Result> {
    match configured() {
        Ok(Some(fault)) if fault.call == call => {
            let n = fault.seen.fetch_add(1, Ordering::SeqCst) + 1;
            if n >= fault.from {
                Err(fault.result)
            } else {
                Ok(())
            }
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_bad_ones_say_why() {
        let f = parse("vkQueueSubmit2:device-lost").unwrap();
        assert_eq!(
            (f.call, f.result, f.from),
            ("vkQueueSubmit2", vk::Result::ERROR_DEVICE_LOST, 1)
        );
        let f = parse("vkAllocateMemory:out-of-device-memory@3").unwrap();
        assert_eq!(
            (f.result, f.from),
            (vk::Result::ERROR_OUT_OF_DEVICE_MEMORY, 3)
        );
        assert_eq!(
            parse("vkWaitForFences:timeout").unwrap().result,
            vk::Result::TIMEOUT
        );
        for bad in [
            "",
            "vkQueueSubmit2",
            "vkFoo:device-lost",
            "vkQueueSubmit2:timeout",
            "vkAllocateMemory:melted",
            "vkAllocateMemory:device-lost@0",
        ] {
            let e = parse(bad).unwrap_err();
            assert!(e.starts_with(VARIABLE) && !e.contains('\n'), "{e}");
        }
    }
}
