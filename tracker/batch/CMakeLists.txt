# persona_batch: a dialogue library in one process (a manifest of voice lines -> per-line alignment
# and animation files, a report; shards of a manifest for several machines).
add_library(persona_batch batch.cpp)
add_library(persona::batch ALIAS persona_batch)
target_include_directories(persona_batch PUBLIC ${PROJECT_SOURCE_DIR}/tracker/include)
target_link_libraries(persona_batch PUBLIC persona::core persona::speech
                      PRIVATE persona::audio persona::animation Threads::Threads nlohmann_json::nlohmann_json)
target_compile_definitions(persona_batch PRIVATE PERSONA_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
persona_target_defaults(persona_batch)
