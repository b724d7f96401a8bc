# Tests of algorithms/ (nn core and DDPG learner). Self-contained: tests/CMakeLists.txt only needs
# add_subdirectory(algorithms).
add_executable(algorithms_nn_test
  nn/mlp_test.cc
  nn/mlp_fit_test.cc
  nn/adam_test.cc
  nn/normalizer_test.cc
  nn/gaussian_ensemble_test.cc
  nn/serialization_test.cc
  ddpg_test.cc)
target_link_libraries(algorithms_nn_test PRIVATE algorithms GTest::gtest_main)
gtest_discover_tests(algorithms_nn_test)

# Its own binary: it replaces malloc to count allocations, which must not affect other tests.
add_executable(algorithms_nn_allocation_test nn/allocation_test.cc)
target_link_libraries(algorithms_nn_allocation_test PRIVATE algorithms GTest::gtest_main)
gtest_discover_tests(algorithms_nn_allocation_test)
