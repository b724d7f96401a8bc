add_library(sim
  # The Simbody Fetch arm (arm/) and its internals (arm/internal/).
  arm/fetch_arm.cc
  arm/fetch_arm_config.cc
  arm/internal/arm_stepper.cc
  arm/internal/box_contact.cc
  arm/internal/fetch_model.cc
  arm/internal/robot_dynamics.cc
  arm/internal/scene_contacts.cc
  arm/internal/weld_controller.cc
  # The Modular Goal Fetch Arm task on top of the arm.
  task/perturbation.cc
  task/placements.cc
  task/modular_fetch_task.cc
  task/modular_fetch_env.cc
  task/fetch_experts.cc
  # Tools: rendering, action files, scripted controllers.
  tools/action_csv.cc
  tools/png_writer.cc
  tools/render.cc
  tools/scripted.cc
  # The point-mass env: a fast fixture for engine and CLI tests.
  fixtures/point_mass_env.cc)
find_package(ZLIB REQUIRED)  # PNG output (zlib1g-dev)
target_link_libraries(sim PUBLIC engine SimTKsimbody PRIVATE ZLIB::ZLIB)
# Debian builds Simbody 3.7 without NDEBUG, and its headers change StateImpl's inline code and
# layout with NDEBUG: a translation unit that includes Simbody headers with -DNDEBUG crashes
# inside realizeTopology (free() of a bad pointer). Every such unit must see NDEBUG undefined.
# Only arm/internal/ and the renderer include Simbody; every other header is Simbody-free.
set_source_files_properties(
  arm/fetch_arm.cc arm/internal/arm_stepper.cc arm/internal/box_contact.cc
  arm/internal/fetch_model.cc arm/internal/robot_dynamics.cc arm/internal/scene_contacts.cc
  arm/internal/weld_controller.cc tools/render.cc
  PROPERTIES COMPILE_OPTIONS -UNDEBUG)
