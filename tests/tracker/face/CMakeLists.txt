# The identity fit, deformation transfer and the per-frame solve on the generated face model (CPU).
if(PERSONA_SANITIZE_ONLY OR NOT TARGET persona_reference_head_assets)
  return()
endif()
persona_add_test(face_tests
  SOURCES identity_fit_test.cpp deformation_transfer_test.cpp frame_solver_test.cpp
  LIBS persona::face
  LABELS cpu)
add_dependencies(face_tests persona_reference_head_assets)

# The video path end to end on engine renders: dlib landmarks, identity fit, transfer, per-frame solve,
# and `persona track` on a folder of renders.
if(TARGET persona_engine)
  persona_add_test(face_closed_loop_tests
    SOURCES closed_loop_test.cpp
    LIBS persona::face persona::video persona::engine persona::animation persona::synth persona::audio
    LABELS vulkan)
  add_dependencies(face_closed_loop_tests persona_reference_head_assets)
  target_link_libraries(face_closed_loop_tests PRIVATE nlohmann_json::nlohmann_json)
  if(TARGET persona)
    target_compile_definitions(face_closed_loop_tests PRIVATE PERSONA_CLI="$<TARGET_FILE:persona>")
    add_dependencies(face_closed_loop_tests persona)
  else()
    target_compile_definitions(face_closed_loop_tests PRIVATE PERSONA_CLI="")
  endif()
endif()

# `persona track`'s inputs and outputs on a video made from renders (own audio track, CSV, ARKit CSV
# and glTF, --render-out, audio shorter or longer than the video); and the GRID clips of ../shared/data (skipped without them).
if(TARGET persona)
  persona_add_test(track_io_tests
    SOURCES track_io_test.cpp
    LIBS persona::face persona::video persona::synth persona::audio persona::animation persona::engine
         nlohmann_json::nlohmann_json
    LABELS vulkan)
  target_compile_definitions(track_io_tests PRIVATE PERSONA_CLI="$<TARGET_FILE:persona>")
  add_dependencies(track_io_tests persona persona_reference_head_assets)
endif()
persona_add_test(grid_tracking_tests
  SOURCES grid_tracking_test.cpp
  LIBS persona::face persona::video persona::speech persona::audio persona::animation
  LABELS shared)
add_dependencies(grid_tracking_tests persona_reference_head_assets)

# Pupils and gaze on engine renders with known eye-look coefficients (dlib landmarks, lavapipe).
if(TARGET persona_engine)
  persona_add_test(face_gaze_tests
    SOURCES gaze_test.cpp
    LIBS persona::face persona::video persona::engine
    LABELS vulkan)
  add_dependencies(face_gaze_tests persona_reference_head_assets)
endif()
