//! The counter sees an allocation, so that a no-allocation test built on it can fail.

#[global_allocator]
static ALLOCATOR: alloc_count::Counting = alloc_count::Counting;

#[test]
fn the_counter_sees_allocations() {
    let before = alloc_count::allocations();
    let v = std::hint::black_box(vec![1.0f64; 16]);
    assert!(alloc_count::allocations() > before);
    drop(v);
    let after = alloc_count::allocations();
    let w = std::hint::black_box(Vec::<f64>::with_capacity(0));
    assert_eq!(
        alloc_count::allocations(),
        after,
        "an empty Vec allocates nothing"
    );
    drop(w);
}
