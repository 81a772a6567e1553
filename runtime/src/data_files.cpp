// Where a runtime finds its data: the avatar, the phone-to-units matrix and the face model. An installed
// library looks in the share folder beside it; the build tree's own library in the build tree.
#include <dlfcn.h>

#include <cstdlib>

#include "persona/runtime/runtime.h"

namespace persona::runtime {
namespace fs = std::filesystem;
namespace {

constexpr const char* kAvatar = "reference_head.glb";
constexpr const char* kPhonemeMap = "phone_to_units.json";
constexpr const char* kFaceModel = "face_model.bin";

// <datadir>/persona for a library installed in <libdir> (the path between them is set at build time).
fs::path installed_data_dir() {
  Dl_info info{};
  if (!dladdr(reinterpret_cast<void*>(&installed_data_dir), &info) || !info.dli_fname) return {};
  std::error_code ec;
  const fs::path library = fs::canonical(info.dli_fname, ec);
  if (ec) return {};
  const fs::path share = (library.parent_path() / PERSONA_DATA_FROM_LIBDIR).lexically_normal();
  return fs::exists(share / kPhonemeMap, ec) ? share : fs::path{};
}

}  // namespace

Result<DataFiles> find_data_files(DataFiles files, const fs::path& dir) {
  fs::path base = dir;
  if (base.empty()) {
    if (const char* env = std::getenv("PERSONA_DATA_DIR"); env && *env) base = env;
  }
  if (base.empty()) base = installed_data_dir();
  const auto pick = [&](fs::path& file, const char* name, const fs::path& build_tree) {
    if (!file.empty()) return;
    file = base.empty() ? build_tree : base / name;
  };
  pick(files.avatar, kAvatar, fs::path(PERSONA_ASSETS_BUILD_DIR) / kAvatar);
  pick(files.phoneme_map, kPhonemeMap, fs::path(PERSONA_ASSETS_DIR) / "phoneme_map" / kPhonemeMap);
  pick(files.face_model, kFaceModel, fs::path(PERSONA_ASSETS_BUILD_DIR) / kFaceModel);
  std::error_code ec;
  for (const fs::path* f : {&files.avatar, &files.phoneme_map, &files.face_model})
    if (!fs::is_regular_file(*f, ec)) return Error{ErrorCode::not_found, "persona data file not found", f->string()};
  return files;
}

}  // namespace persona::runtime
