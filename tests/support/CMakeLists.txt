# Shared test support. allocation_counter replaces the global operator new/delete of the binary
# that links it (an object library, so the replacement is always linked in).
add_library(masa_test_allocation_counter OBJECT allocation_counter.cpp)
target_include_directories(masa_test_allocation_counter PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(masa_test_allocation_counter PRIVATE ${MASA_WARNINGS})
