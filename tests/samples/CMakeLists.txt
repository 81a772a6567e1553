# The samples, run the way a user runs them, on lavapipe with validation on:
#   embed_install  samples/embed built against the installed package (cmake --install into a scratch
#                  prefix, find_package and pkg-config), then run
#   viewer_xvfb    the viewer in a virtual X display for a fixed number of frames, two screenshots compared
#   viewer_live    the viewer in real time: a file with its sound and the microphone on ALSA's null
#                  device, and a missing camera and microphone refused
if(PERSONA_SANITIZE_ONLY OR NOT TARGET persona_c)
  return()
endif()
add_test(NAME embed_install
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/embed_install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(embed_install PROPERTIES LABELS vulkan TIMEOUT 900
  ENVIRONMENT "VK_ICD_FILENAMES=${PERSONA_LAVAPIPE_ICD}")
if(TARGET persona_viewer)
  add_test(NAME viewer_xvfb
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh $<TARGET_FILE:persona_viewer>
            $<TARGET_FILE:persona_png_compare>)
  set_tests_properties(viewer_xvfb PROPERTIES LABELS vulkan TIMEOUT 600
    ENVIRONMENT "VK_ICD_FILENAMES=${PERSONA_LAVAPIPE_ICD}")
  add_test(NAME viewer_live COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_live_test.sh $<TARGET_FILE:persona_viewer>)
  set_tests_properties(viewer_live PROPERTIES LABELS vulkan TIMEOUT 600
    ENVIRONMENT "VK_ICD_FILENAMES=${PERSONA_LAVAPIPE_ICD}")
endif()
