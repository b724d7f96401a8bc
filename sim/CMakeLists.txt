add_library(sim
  perturbation.cc
  point_mass_env.cc
  modular_fetch_task.cc
  modular_fetch_env.cc
  # The Simbody Fetch arm.
  action_csv.cc
  arm_stepper.cc
  box_contact.cc
  fetch_arm.cc
  fetch_arm_config.cc
  fetch_experts.cc
  fetch_model.cc
  placements.cc
  png_writer.cc
  render.cc
  robot_dynamics.cc
  scene_contacts.cc
  scripted.cc
  weld_controller.cc)
find_package(ZLIB REQUIRED)  # PNG output (zlib1g-dev)
target_link_libraries(sim PUBLIC engine SimTKsimbody PRIVATE ZLIB::ZLIB)
# Debian builds Simbody 3.7 without NDEBUG, and its headers change StateImpl's inline code and
# layout with NDEBUG: a translation unit that includes Simbody headers with -DNDEBUG crashes
# inside realizeTopology (free() of a bad pointer). Every such unit must see NDEBUG undefined.
# The public headers (fetch_arm.h, arm_state.h, scripted.h, ...) include no Simbody header.
set_source_files_properties(
  arm_stepper.cc box_contact.cc fetch_arm.cc fetch_model.cc render.cc robot_dynamics.cc
  scene_contacts.cc weld_controller.cc
  PROPERTIES COMPILE_OPTIONS -UNDEBUG)
