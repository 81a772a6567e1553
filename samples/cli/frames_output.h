#pragma once
// --format for `persona animate` and `persona track`: what --out holds, and the face-state exports
// both commands write (animation_io.h for the text formats, gltf_export.h for the .glb).
#include <string>
#include <vector>

#include "persona/core/error.h"
#include "persona/core/face_state.h"

namespace persona::cli {

enum class OutputFormat { json, csv, arkit_csv, gltf };

// --format's names, as CLI11 checks them.
inline const std::vector<std::string> kOutputFormatNames = {"json", "csv", "arkit-csv", "gltf"};

// An explicit --format wins; else --out's extension picks it (.json, .csv, .glb; any case).
// invalid_argument for an unknown name or extension, and for glTF into a .gltf file (a .glb is written).
Result<OutputFormat> output_format(const std::string& format, const std::string& out);

// The file extension `format` writes (without the dot): json, csv (both CSVs), glb.
const char* output_extension(OutputFormat format);

struct OutputChoice {
  OutputFormat format = OutputFormat::json;
  std::string avatar;  // what gltf animates
};
// output_format, and the avatar (empty: the reference head), which must exist for gltf (not_found).
Result<OutputChoice> choose_output(const std::string& format, const std::string& out, const std::string& avatar);

// `frames` as `format` (json and csv: animate's frame files, animation_io.h). glTF animates `avatar`.
Result<void> write_face_frames(OutputFormat format, const std::string& out, const std::vector<FaceState>& frames,
                               double fps, const std::string& avatar);

}  // namespace persona::cli
