add_library(experiments
  registry.cc
  commands.cc
  arm_commands.cc)
target_link_libraries(experiments PUBLIC engine sim algorithms)

add_executable(im3hrl main.cc)
target_link_libraries(im3hrl PRIVATE experiments CLI11::CLI11)
set_target_properties(im3hrl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
