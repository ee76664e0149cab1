#pragma once
// Counts calls of the global operator new (every form) made on any thread while counting is on.
// Link the masa_test_allocation_counter object library: it replaces operator new/delete of the
// whole test binary.
namespace masa::test {

// Starts counting from zero.
void start_counting_allocations();
// Stops counting and returns the allocations seen since start_counting_allocations().
long stop_counting_allocations();

}  // namespace masa::test
