# Benchmark-only programs. The libtorch side of `im3hrl bench nn` is built only when libtorch is
# installed (Debian: libtorch-dev); nothing in the engine or the tests depends on it.
option(IM3HRL_TORCH_BENCH "build tests/bench/torch_nn_bench when libtorch is found" ON)
if(IM3HRL_TORCH_BENCH)
  find_path(IM3HRL_TORCH_INCLUDE_DIR torch/torch.h PATHS /usr/include/torch/csrc/api/include)
  find_library(IM3HRL_TORCH_LIBRARY torch)
  find_library(IM3HRL_TORCH_CPU_LIBRARY torch_cpu)
  find_library(IM3HRL_C10_LIBRARY c10)
  if(IM3HRL_TORCH_INCLUDE_DIR AND IM3HRL_TORCH_LIBRARY AND IM3HRL_TORCH_CPU_LIBRARY AND
     IM3HRL_C10_LIBRARY)
    message(STATUS "libtorch found: building tests/bench/torch_nn_bench")
    add_executable(torch_nn_bench torch_nn_bench.cc)
    target_include_directories(torch_nn_bench SYSTEM PRIVATE ${IM3HRL_TORCH_INCLUDE_DIR})
    target_link_libraries(torch_nn_bench PRIVATE ${IM3HRL_TORCH_LIBRARY}
                          ${IM3HRL_TORCH_CPU_LIBRARY} ${IM3HRL_C10_LIBRARY})
  else()
    message(STATUS "libtorch not found: `im3hrl bench nn` will report ours only")
  endif()
endif()

# The MuJoCo side of `im3hrl bench env`: built only where Debian's libmujoco-dev is installed,
# linked plainly (its CMake target needs libqhull-dev headers, docs/benchmarks.md).
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  add_executable(fetch_mujoco_bench fetch_mujoco_bench.cc)
  target_include_directories(fetch_mujoco_bench PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(fetch_mujoco_bench PRIVATE ${MUJOCO_LIBRARY})
  set_target_properties(fetch_mujoco_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
else()
  message(STATUS "MuJoCo not found: `im3hrl bench env` will print no reference")
endif()
