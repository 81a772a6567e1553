# Each subcommand lives in its own <name>_command.cpp and registers itself (command.h).
file(GLOB _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(persona ${_cli_sources})
target_link_libraries(persona PRIVATE
  persona::core persona::asset persona::engine persona::audio persona::speech persona::animation
  persona::synth persona::reference_head persona::video persona::face persona::closed_loop persona::batch CLI11::CLI11
  nlohmann_json::nlohmann_json)
target_compile_definitions(persona PRIVATE
  PERSONA_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  PERSONA_ASSETS_BUILD_DIR="${PROJECT_BINARY_DIR}/assets"
  PERSONA_ASSIMP_MODELS_DIR="${PERSONA_ASSIMP_MODELS_DIR}")
persona_target_defaults(persona)
