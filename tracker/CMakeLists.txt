# The tracker's stages, in pipeline order:
# tracker/audio:     audio files in, 16 kHz mono out, split at pauses
# tracker/speech:    words and timed phones (PocketSphinx recognition, known-script alignment)
# tracker/animation: phones -> coarticulated phone vectors -> FACS unit coefficients (matrix M, solver)
# tracker/synth:     flite speech with exact phone times, and scoring against them (demo, tests, eval)
# tracker/video:     frames (files, image sequences, host buffers) -> 68 facial landmarks per frame
# tracker/face:      landmarks -> identity fit of the face model; user blendshapes by deformation transfer
# tracker/batch:     a dialogue library (a manifest of voice lines) -> alignment and animation files, a report
foreach(stage audio speech animation synth video face batch)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
  endif()
endforeach()
