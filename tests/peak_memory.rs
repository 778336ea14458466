//! `host::peak_memory` follows a large allocation and resets. Alone in its test binary: the peak
//! is the whole process's, which other tests running beside it would move.

#[test]
fn the_peak_grows_with_a_large_allocation_and_resets() {
    use vkshade::host::{peak_memory, reset_peak_memory};
    assert!(reset_peak_memory());
    let before = peak_memory().expect("VmHWM");
    let block = vec![1u8; 64 << 20];
    std::hint::black_box(&block);
    let during = peak_memory().expect("VmHWM");
    assert!(during >= before + (48 << 20), "{before} → {during}");
    drop(block);
    assert!(reset_peak_memory());
    assert!(peak_memory().expect("VmHWM") < during, "reset");
}
