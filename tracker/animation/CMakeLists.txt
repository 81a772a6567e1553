# persona_animation: timed phones -> coarticulated phone vectors -> FACS unit coefficients (matrix M from
# assets/phoneme_map, box-constrained solver shared with the joint tracker), and the stage's file formats.
find_path(LBFGSPP_INCLUDE_DIR LBFGSB.h REQUIRED)  # liblbfgspp-dev: header-only L-BFGS-B on Eigen
add_library(persona_animation
  src/phoneme_map.cpp
  src/box_solver.cpp
  src/animation.cpp
  src/voice_energy.cpp
  src/animation_io.cpp)
add_library(persona::animation ALIAS persona_animation)
target_include_directories(persona_animation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
if(NOT LBFGSPP_INCLUDE_DIR STREQUAL "/usr/include")
  target_include_directories(persona_animation SYSTEM PRIVATE ${LBFGSPP_INCLUDE_DIR})
endif()
target_link_libraries(persona_animation PUBLIC persona::core Eigen3::Eigen nlohmann_json::nlohmann_json)
persona_target_defaults(persona_animation)
