#include "frames_output.h"

#include <algorithm>
#include <filesystem>

#include "render_support.h"
#include "persona/engine/gltf_export.h"
#include "persona/tracker/animation_io.h"

namespace persona::cli {

Result<OutputFormat> output_format(const std::string& format, const std::string& out) {
  std::string ext = std::filesystem::path(out).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  std::string name = format;
  if (name.empty()) {
    if (ext == ".json") name = "json";
    else if (ext == ".csv") name = "csv";
    else if (ext == ".glb") name = "gltf";
    else
      return Error{ErrorCode::invalid_argument,
                   "cannot tell the format from --out's extension: end it in .json, .csv or .glb, or give --format", out};
  }
  if (name == "json") return OutputFormat::json;
  if (name == "csv") return OutputFormat::csv;
  if (name == "arkit-csv") return OutputFormat::arkit_csv;
  if (name == "gltf") {
    if (ext == ".gltf") return Error{ErrorCode::invalid_argument, "--format gltf writes a binary glTF: name --out *.glb", out};
    return OutputFormat::gltf;
  }
  return Error{ErrorCode::invalid_argument, "unknown --format '" + format + "' (json, csv, arkit-csv or gltf)", out};
}

const char* output_extension(OutputFormat format) {
  switch (format) {
    case OutputFormat::json: return "json";
    case OutputFormat::csv:
    case OutputFormat::arkit_csv: return "csv";
    case OutputFormat::gltf: return "glb";
  }
  return "json";
}

Result<OutputChoice> choose_output(const std::string& format, const std::string& out, const std::string& avatar) {
  auto chosen = output_format(format, out);
  if (!chosen) return chosen.error();
  OutputChoice choice{*chosen, avatar.empty() ? default_avatar_path() : avatar};
  std::error_code ec;
  if (choice.format == OutputFormat::gltf && !std::filesystem::is_regular_file(choice.avatar, ec))
    return Error{ErrorCode::not_found, "avatar file not found", choice.avatar};
  return choice;
}

Result<void> write_face_frames(OutputFormat format, const std::string& out, const std::vector<FaceState>& frames,
                               double fps, const std::string& avatar) {
  switch (format) {
    case OutputFormat::json: return animation::write_text_file(out, animation::frames_to_json(frames, fps));
    case OutputFormat::csv: return animation::write_text_file(out, animation::frames_to_csv(frames));
    case OutputFormat::arkit_csv: return animation::write_text_file(out, animation::frames_to_arkit_csv(frames, fps));
    case OutputFormat::gltf: return write_gltf_animation(out, avatar, frames);
  }
  return Error{ErrorCode::internal, "unhandled output format", out};
}

}  // namespace persona::cli
