# persona_lip_sync: articulation of the audio path measured on the reference head (lip_sync.h);
# persona_lip_sync_eval runs it over the speech harness's sentences (docs/lip_sync.md).
if(NOT TARGET persona_reference_head_assets)
  return()
endif()
add_library(persona_lip_sync lip_sync.cpp)
add_library(persona::lip_sync ALIAS persona_lip_sync)
target_include_directories(persona_lip_sync PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(persona_lip_sync PUBLIC persona::core persona::asset persona::animation
                      PRIVATE persona::reference_head)
persona_target_defaults(persona_lip_sync)

add_executable(persona_lip_sync_eval main.cpp)
target_link_libraries(persona_lip_sync_eval PRIVATE persona::lip_sync persona::animation persona::synth CLI11::CLI11)
target_compile_definitions(persona_lip_sync_eval PRIVATE
  PERSONA_EVAL_SENTENCES="${PROJECT_SOURCE_DIR}/bench/speech_eval/sentences.txt"
  PERSONA_REFERENCE_HEAD="${PROJECT_BINARY_DIR}/assets/reference_head.glb"
  PERSONA_PHONEME_MAP="${PROJECT_SOURCE_DIR}/assets/phoneme_map/phone_to_units.json")
add_dependencies(persona_lip_sync_eval persona_reference_head_assets)
persona_target_defaults(persona_lip_sync_eval)

# Against real talking faces: dlib's landmarks on a video, the speech path on its audio and script.
add_library(persona_lip_sync_real real_faces.cpp)
add_library(persona::lip_sync_real ALIAS persona_lip_sync_real)
target_include_directories(persona_lip_sync_real PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(persona_lip_sync_real PUBLIC persona::lip_sync persona::animation persona::speech persona::video
                      PRIVATE persona::audio)
persona_target_defaults(persona_lip_sync_real)

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(persona_lip_sync_real_eval real_main.cpp)
target_include_directories(persona_lip_sync_real_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(persona_lip_sync_real_eval PRIVATE persona::lip_sync_real CLI11::CLI11 ${OpenCV_LIBS})
target_compile_definitions(persona_lip_sync_real_eval PRIVATE
  PERSONA_REFERENCE_HEAD="${PROJECT_BINARY_DIR}/assets/reference_head.glb"
  PERSONA_PHONEME_MAP="${PROJECT_SOURCE_DIR}/assets/phoneme_map/phone_to_units.json")
add_dependencies(persona_lip_sync_real_eval persona_reference_head_assets)
persona_target_defaults(persona_lip_sync_real_eval)
