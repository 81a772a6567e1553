# persona_core: the contract every module shares — the face state, the blendshape vocabularies
# (46 FACS units, 52 ARKit names) and the one mapping between them, errors, logging, and the edit path
# (sequence alignment) that scoring and script anchoring share.
add_library(persona_core
  src/log.cpp
  src/blendshapes.cpp
  src/edit_path.cpp
  src/error.cpp)
add_library(persona::core ALIAS persona_core)
target_include_directories(persona_core PUBLIC include)
# The log header formats with fmt; spdlog stays inside log.cpp.
target_link_libraries(persona_core PUBLIC fmt::fmt PRIVATE spdlog::spdlog)
persona_target_defaults(persona_core)
