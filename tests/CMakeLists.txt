include(GoogleTest)
add_subdirectory(algorithms)
