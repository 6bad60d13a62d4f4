# tcestd::estimators — the algorithms of Chapters 2-6. Eigen only: no I/O, no logging.
add_library(tcestd_estimators
  # Chapters 4-5: the driveline and the clutch torque
  src/torque/tire_radius.cpp
  src/torque/vehicle_speed.cpp
  src/torque/clutch_state.cpp
  src/torque/ctm.cpp
  src/torque/transient_slip.cpp
  src/torque/compensation.cpp
  src/torque/converter.cpp
  src/torque/ekf_ui.cpp
  src/torque/ekf_ui_model.cpp
  src/torque/ekf_ui_exponential.cpp
  # Chapters 2-3: the touchpoint
  src/touchpoint/actuator_model.cpp
  src/touchpoint/ball_ramp_friction.cpp
  src/touchpoint/trigger.cpp
  src/touchpoint/adaptive.cpp
  src/touchpoint/backstepping.cpp
  src/touchpoint/direct.cpp
  src/touchpoint/touchpoint_stage.cpp
  src/touchpoint/identify.cpp
  src/touchpoint/cam_reference.cpp
  # Chapter 6: the friction coefficient, its table, the fused torque
  src/friction/mu_direct.cpp
  src/friction/adaptive_table.cpp
  src/friction/torque_fusion.cpp
  # The pipeline that runs them in order
  src/pipeline/pipeline.cpp
  src/pipeline/driveline_stages.cpp
  src/pipeline/clutch_stages.cpp)
add_library(tcestd::estimators ALIAS tcestd_estimators)
target_include_directories(tcestd_estimators PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tcestd_estimators PUBLIC Eigen3::Eigen)
target_compile_features(tcestd_estimators PUBLIC cxx_std_20)
tcestd_warnings(tcestd_estimators)
# Installed as tcestd::estimators (cmake/TcestdPackage.cmake): the static library, its headers.
set_target_properties(tcestd_estimators PROPERTIES EXPORT_NAME estimators)
install(TARGETS tcestd_estimators EXPORT tcestdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
