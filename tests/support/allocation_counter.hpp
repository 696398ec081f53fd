#pragma once
/// Heap allocations since program start, counted by a replacement of the global operator new
/// (tests/support/allocation_counter.cpp).  Only the test_no_allocation executable links it.
long heap_allocations();
