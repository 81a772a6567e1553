# persona_face: the user's face from landmarks (paper section 4.2): identity fit of the face model and
# user blendshapes by deformation transfer, the per-frame solve of pose and unit coefficients (4.3), gaze
# from the pupils, and the pipeline as one object (Tracker).
add_library(persona_face identity_fit.cpp deformation_transfer.cpp frame_solver.cpp gaze.cpp tracker.cpp)
add_library(persona::face ALIAS persona_face)
target_include_directories(persona_face PUBLIC ${PROJECT_SOURCE_DIR}/tracker/include)
target_link_libraries(persona_face PUBLIC persona::core persona::reference_head persona::video persona::animation
                      Eigen3::Eigen glm::glm)
persona_target_defaults(persona_face)
