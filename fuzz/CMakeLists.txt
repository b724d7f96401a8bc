# libFuzzer targets (clang only; scripts/fuzz.sh configures a build for them). The libraries are
# compiled with -fsanitize=fuzzer-no-link by that script; only the targets link the fuzzer.
function(im3hrl_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE engine)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endfunction()

# The spec parser with the fake env and agent of the engine tests and the point-mass env (no
# Simbody, no learners: the parser and the registry's config readers are what is fuzzed).
im3hrl_fuzzer(spec_fuzzer spec_fuzzer.cc ${CMAKE_SOURCE_DIR}/sim/fixtures/point_mass_env.cc
              ${CMAKE_SOURCE_DIR}/sim/task/perturbation.cc)
im3hrl_fuzzer(action_csv_fuzzer action_csv_fuzzer.cc ${CMAKE_SOURCE_DIR}/sim/tools/action_csv.cc)
im3hrl_fuzzer(result_reader_fuzzer result_reader_fuzzer.cc)
