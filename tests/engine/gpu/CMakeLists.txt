# Device tests (label vulkan: lavapipe, validation on) and the CPU-only parts (label cpu).
set(_gpu_test_defs
  PERSONA_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  PERSONA_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/image-output")

persona_add_test(engine_gpu_tests
  SOURCES engine_test.cpp deform_test.cpp image_test.cpp host_device_test.cpp image_compare.cpp corpus_render_test.cpp
  LIBS persona::engine persona::test_support PkgConfig::STB
  LABELS vulkan)
if(TARGET engine_gpu_tests)
  target_compile_definitions(engine_gpu_tests PRIVATE ${_gpu_test_defs})
endif()
# The speed smoke check runs alone: lavapipe renders on the CPUs, and a test beside it loads the
# pass and not the memcpy baseline it is divided by (ratio 17 against its bound of 15 with the
# speech tests beside it in one CI run, 5.0 measured with a build beside it).
persona_add_test(engine_gpu_speed_tests
  SOURCES speed_test.cpp
  LIBS persona::engine persona::test_support
  LABELS vulkan
  SERIAL)

# The missing-driver path runs in its own process: it points the loader at a driver file that does
# not exist before any Vulkan call (and so is not labelled vulkan, which would select lavapipe).
persona_add_test(engine_gpu_missing_device_tests
  SOURCES missing_device_test.cpp
  LIBS persona::engine
  LABELS cpu)

# The CLI commands end to end (exit code 0 and a PNG written; exit codes of failures: command.h).
if(TARGET persona)
  target_compile_definitions(engine_gpu_tests PRIVATE PERSONA_CLI_PATH="$<TARGET_FILE:persona>")  # corpus_render_test
  set(_cli_dir ${CMAKE_CURRENT_BINARY_DIR}/cli-output)
  # Made here, not by whichever test happens to run first: the demo test redirects its log into it
  # before persona runs, and the tests run in parallel in any order.
  file(MAKE_DIRECTORY ${_cli_dir})
  # The PNG of an earlier run is removed first, so only this run's image can pass; it must be a PNG of
  # the asked size (ffprobe reads its header).
  add_test(NAME cli_render_writes_png
    COMMAND sh -c "rm -f '${_cli_dir}/render.png' && $<TARGET_FILE:persona> render --avatar '${PERSONA_ASSIMP_MODELS_DIR}/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf' --size 96x64 --yaw 30 --weights target0=0.5,nosuchtarget=1 --out '${_cli_dir}/render.png' && test \"$(ffprobe -v error -show_entries stream=codec_name,width,height -of csv=p=0 '${_cli_dir}/render.png')\" = 'png,96,64'")
  set_tests_properties(cli_render_writes_png PROPERTIES
    ENVIRONMENT "VK_ICD_FILENAMES=${PERSONA_LAVAPIPE_ICD}" ENVIRONMENT_MODIFICATION "PERSONA_VALIDATION=set:1")
  # A missing avatar is exit code 3 (command.h), not just any failure (a crash would also be non-zero).
  add_test(NAME cli_render_missing_avatar_fails
    COMMAND sh -c "$<TARGET_FILE:persona> render --avatar '${_cli_dir}/does-not-exist.glb' --out '${_cli_dir}/x.png'; test $? -eq 3")
  set_tests_properties(cli_render_missing_avatar_fails PROPERTIES LABELS cpu)
  # The main job end to end (speech, alignment, animation, every frame rendered, ffmpeg): it must
  # exit 0, leave a playable video with an audio and a video stream, and log no validation message.
  add_test(NAME cli_demo_end_to_end
    COMMAND sh -c "rm -rf '${_cli_dir}/demo' && $<TARGET_FILE:persona> demo --out-dir '${_cli_dir}/demo' > '${_cli_dir}/demo.log' 2>&1; rc=$?; cat '${_cli_dir}/demo.log'; test $rc -eq 0 && ! grep -q 'vulkan validation' '${_cli_dir}/demo.log' && test -s '${_cli_dir}/demo/demo.png' && test \"$(ffprobe -v error -show_entries stream=codec_type -of csv=p=0 '${_cli_dir}/demo/demo.mp4' | sort | tr '\\n' ' ')\" = 'audio video '")
  set_tests_properties(cli_demo_end_to_end PROPERTIES
    ENVIRONMENT "VK_ICD_FILENAMES=${PERSONA_LAVAPIPE_ICD}" ENVIRONMENT_MODIFICATION "PERSONA_VALIDATION=set:1")
  set_tests_properties(cli_render_writes_png cli_demo_end_to_end PROPERTIES LABELS vulkan)
endif()
