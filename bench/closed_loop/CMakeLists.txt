# persona_closed_loop: the paper's Table 2 with exact ground truth (closed_loop.h); run by
# `persona bench closed-loop` and, on a short clip, by tests/bench.
add_library(persona_closed_loop closed_loop.cpp)
add_library(persona::closed_loop ALIAS persona_closed_loop)
target_include_directories(persona_closed_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(persona_closed_loop PUBLIC persona::core persona::face
                      PRIVATE persona::engine persona::asset persona::reference_head persona::video
                              persona::speech persona::audio persona::animation persona::synth
                              Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(persona_closed_loop PRIVATE
  PERSONA_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  PERSONA_ASSETS_BUILD_DIR="${PROJECT_BINARY_DIR}/assets")
add_dependencies(persona_closed_loop persona_reference_head_assets)
persona_target_defaults(persona_closed_loop)
