persona_add_test(animation_tests
  SOURCES phoneme_map_test.cpp box_solver_test.cpp animation_test.cpp animation_io_test.cpp voice_energy_test.cpp
  LIBS persona::animation
  LABELS cpu SANITIZE)
# A ratio to a fixed dense solve per frame, in the same process: a gross slowdown fails (not under
# the sanitizers, which slow the two sides differently).
persona_add_test(animation_speed_test SOURCES speed_test.cpp LIBS persona::animation LABELS cpu)
if(TARGET persona)
  add_test(NAME cli_animate_voice_energy
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_animate_test.sh $<TARGET_FILE:persona> ${CMAKE_CURRENT_BINARY_DIR}/cli-animate)
  set_tests_properties(cli_animate_voice_energy PROPERTIES LABELS cpu)
  add_test(NAME cli_animate_formats
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_export_test.sh $<TARGET_FILE:persona> ${CMAKE_CURRENT_BINARY_DIR}/cli-export)
  set_tests_properties(cli_animate_formats PROPERTIES LABELS cpu)
endif()
