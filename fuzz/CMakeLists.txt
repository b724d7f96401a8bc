# libFuzzer targets (clang only; scripts/fuzz.sh configures a build for them). The libraries are
# compiled with -fsanitize=fuzzer-no-link by that script; only the targets link the fuzzer.
# The inputs (fuzz_inputs.cc) need the engine, the point-mass env and the action-CSV reader only:
# no Simbody, no learners.
add_library(im3hrl_fuzz_inputs fuzz_inputs.cc ${CMAKE_SOURCE_DIR}/sim/fixtures/point_mass_env.cc
            ${CMAKE_SOURCE_DIR}/sim/task/perturbation.cc ${CMAKE_SOURCE_DIR}/sim/tools/action_csv.cc)
target_link_libraries(im3hrl_fuzz_inputs PUBLIC engine)

function(im3hrl_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE im3hrl_fuzz_inputs)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endfunction()

im3hrl_fuzzer(spec_fuzzer)
im3hrl_fuzzer(action_csv_fuzzer)
im3hrl_fuzzer(result_reader_fuzzer)
