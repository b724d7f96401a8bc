include(GoogleTest)

# ---- sim: the Simbody Fetch arm (tests/sim) ----
# Tests that include Simbody headers must see NDEBUG undefined, like the sim library (see
# sim/CMakeLists.txt); the others use only the Simbody-free public headers.
function(im3hrl_sim_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sim GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
im3hrl_sim_test(sim_fetch_arm_test sim/fetch_arm_test.cc)
im3hrl_sim_test(sim_scripted_test sim/scripted_test.cc)
im3hrl_sim_test(sim_fetch_arm_alloc_test sim/fetch_arm_alloc_test.cc)
im3hrl_sim_test(sim_action_csv_test sim/action_csv_test.cc)
im3hrl_sim_test(sim_placements_test sim/placements_test.cc)
im3hrl_sim_test(sim_box_contact_test sim/box_contact_test.cc)
im3hrl_sim_test(sim_render_test sim/render_test.cc)
find_package(ZLIB REQUIRED)
target_link_libraries(sim_render_test PRIVATE ZLIB::ZLIB)
im3hrl_sim_test(sim_robot_dynamics_test sim/robot_dynamics_test.cc)
target_compile_options(sim_box_contact_test PRIVATE -UNDEBUG)
target_compile_options(sim_robot_dynamics_test PRIVATE -UNDEBUG)

# The MuJoCo side of `im3hrl bench env`: built only where Debian's libmujoco-dev is installed,
# linked plainly (its CMake target needs libqhull-dev headers, fetch-model.md Part 3).
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  add_executable(fetch_mujoco_bench bench/fetch_mujoco_bench.cc)
  target_include_directories(fetch_mujoco_bench PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(fetch_mujoco_bench PRIVATE ${MUJOCO_LIBRARY})
  set_target_properties(fetch_mujoco_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
else()
  message(STATUS "MuJoCo not found: `im3hrl bench env` will print no reference")
endif()

add_test(NAME sim_trace_cli_test
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sim/trace_cli_test.sh $<TARGET_FILE:im3hrl>)
