include(GoogleTest)
add_subdirectory(algorithms)
add_subdirectory(bench)
