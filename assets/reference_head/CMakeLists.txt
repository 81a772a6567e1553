# The reference head: a generator run at build time writes reference_head.glb (skinned, 52 ARKit
# morph targets, albedo atlas) and face_model.bin (FORMAT.md); persona_reference_head loads the
# face model for the tracker.
add_library(persona_reference_head src/face_model.cpp src/rendered_landmarks.cpp)
add_library(persona::reference_head ALIAS persona_reference_head)
target_include_directories(persona_reference_head PUBLIC include)
target_link_libraries(persona_reference_head PUBLIC persona::core persona::asset Eigen3::Eigen glm::glm
                      PRIVATE nlohmann_json::nlohmann_json)
persona_target_defaults(persona_reference_head)

if(NOT PERSONA_SANITIZE_ONLY)
  add_executable(persona_reference_head_gen
    generator/main.cpp generator/geometry.cpp generator/landmarks.cpp generator/texture.cpp
    generator/shapes.cpp generator/identity.cpp generator/gltf_out.cpp)
  target_include_directories(persona_reference_head_gen PRIVATE generator)
  target_link_libraries(persona_reference_head_gen PRIVATE persona::reference_head TinyGLTF::TinyGLTF PkgConfig::STB
                        Eigen3::Eigen glm::glm)
  persona_target_defaults(persona_reference_head_gen)

  set(PERSONA_REFERENCE_HEAD "${PROJECT_BINARY_DIR}/assets/reference_head.glb")
  set(PERSONA_FACE_MODEL "${PROJECT_BINARY_DIR}/assets/face_model.bin")
  add_custom_command(
    OUTPUT "${PERSONA_REFERENCE_HEAD}" "${PERSONA_FACE_MODEL}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${PROJECT_BINARY_DIR}/assets"
    COMMAND persona_reference_head_gen "${PERSONA_REFERENCE_HEAD}" "${PERSONA_FACE_MODEL}"
    DEPENDS persona_reference_head_gen
    COMMENT "Generating the reference head and its face model"
    VERBATIM)
  add_custom_target(persona_reference_head_assets ALL DEPENDS "${PERSONA_REFERENCE_HEAD}" "${PERSONA_FACE_MODEL}")
endif()

# The contact sheet of every shape and unit (docs/reference_head.png): run on demand with
#   cmake --build <build> --target reference_head_contact_sheet
if(NOT PERSONA_SANITIZE_ONLY AND TARGET persona_engine)
  add_executable(persona_reference_head_sheet tools/contact_sheet.cpp)
  target_link_libraries(persona_reference_head_sheet PRIVATE persona::engine persona::core persona::animation
                        PkgConfig::STB glm::glm)
  persona_target_defaults(persona_reference_head_sheet)
  add_custom_target(reference_head_contact_sheet
    COMMAND persona_reference_head_sheet "${PERSONA_REFERENCE_HEAD}" "${PROJECT_SOURCE_DIR}/docs/reference_head.png"
    DEPENDS persona_reference_head_assets
    COMMENT "Rendering the reference head's contact sheet into docs/reference_head.png"
    VERBATIM)
  # Each phone's column of M on the reference head (docs/visemes.png).
  add_custom_target(viseme_contact_sheet
    COMMAND persona_reference_head_sheet "${PERSONA_REFERENCE_HEAD}" "${PROJECT_SOURCE_DIR}/docs/visemes.png"
            "${PROJECT_SOURCE_DIR}/assets/phoneme_map/phone_to_units.json"
    DEPENDS persona_reference_head_assets
    COMMENT "Rendering each phone's mouth shape into docs/visemes.png"
    VERBATIM)
endif()
