// Bounds-checked reads of glTF accessors: every byte read lies inside its buffer view and buffer,
// type and component type are what the attribute allows, sparse indices are in range and every
// float is finite.
#include <cmath>
#include <cstring>
#include <limits>

#include "gltf_internal.h"
#include "persona/core/log.h"

namespace persona::gltf {
namespace {

// Accessors without a buffer view are zero-filled: cap them so a bogus count cannot exhaust memory.
constexpr std::uint64_t kMaxZeroFilled = std::uint64_t{1} << 24;  // components

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "unknown";
  }
}

int num_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;  // MAT2/MAT3 need column padding rules; nothing persona reads uses them
  }
}

struct ComponentInfo {
  unsigned flag = 0;
  int size = 0;
  const char* name = "unknown";
};

ComponentInfo component_info(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return {kFloat, 4, "FLOAT"};
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return {kU8, 1, "UNSIGNED_BYTE"};
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return {kU16, 2, "UNSIGNED_SHORT"};
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return {kU32, 4, "UNSIGNED_INT"};
    case TINYGLTF_COMPONENT_TYPE_BYTE: return {kI8, 1, "BYTE"};
    case TINYGLTF_COMPONENT_TYPE_SHORT: return {kI16, 2, "SHORT"};
    default: return {};
  }
}

// One component at `p` as a double (exact for every glTF component type).
double decode(const std::uint8_t* p, int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_BYTE: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case TINYGLTF_COMPONENT_TYPE_SHORT: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    default: return 0.0;
  }
}

// glTF's normalized-integer mapping.
double normalize(double v, int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return v / 255.0;
    case TINYGLTF_COMPONENT_TYPE_BYTE: return std::max(v / 127.0, -1.0);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return v / 65535.0;
    case TINYGLTF_COMPONENT_TYPE_SHORT: return std::max(v / 32767.0, -1.0);
    default: return v;
  }
}

// The bytes of buffer view `view` after checking it lies inside its buffer.
std::pair<const std::uint8_t*, std::uint64_t> view_bytes(const Context& ctx, int view, const std::string& what) {
  const auto& m = ctx.model;
  if (view < 0 || static_cast<std::size_t>(view) >= m.bufferViews.size()) {
    ctx.error(what, "bufferView " + std::to_string(view) + " out of range (" + std::to_string(m.bufferViews.size()) +
                        " buffer views)");
  }
  const tinygltf::BufferView& bv = m.bufferViews[static_cast<std::size_t>(view)];
  if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= m.buffers.size()) {
    ctx.error(what, "bufferViews[" + std::to_string(view) + "].buffer " + std::to_string(bv.buffer) + " out of range");
  }
  const auto& data = m.buffers[static_cast<std::size_t>(bv.buffer)].data;
  const std::uint64_t off = bv.byteOffset, len = bv.byteLength;
  if (off > data.size() || len > data.size() - off) {
    ctx.error(what, "bufferViews[" + std::to_string(view) + "] bytes [" + std::to_string(off) + ", " +
                        std::to_string(off + len) + ") exceed buffers[" + std::to_string(bv.buffer) + "] size " +
                        std::to_string(data.size()));
  }
  return {data.data() + off, len};
}

const tinygltf::Accessor& get(const Context& ctx, int accessor, const std::string& object) {
  if (accessor < 0 || static_cast<std::size_t>(accessor) >= ctx.model.accessors.size()) {
    ctx.error(object, "accessor " + std::to_string(accessor) + " out of range (" +
                          std::to_string(ctx.model.accessors.size()) + " accessors)");
  }
  return ctx.model.accessors[static_cast<std::size_t>(accessor)];
}

// Reads every component of the accessor as double, count * components, applying sparse values.
std::vector<double> read_raw(const Context& ctx, int index, int type, unsigned allowed, const std::string& object,
                             int& component_type, bool& normalized) {
  const tinygltf::Accessor& acc = get(ctx, index, object);
  const std::string what = object + " (accessor " + std::to_string(index) + ")";
  if (acc.type != type) {
    ctx.error(what, std::string("type ") + type_name(acc.type) + ", expected " + type_name(type));
  }
  const int nc = num_components(type);
  const ComponentInfo ci = component_info(acc.componentType);
  if (nc == 0 || ci.flag == 0 || (ci.flag & allowed) == 0) {
    ctx.error(what, "component type " + std::to_string(acc.componentType) + " (" + ci.name + ") not allowed for " +
                        type_name(type) + " here");
  }
  component_type = acc.componentType;
  normalized = acc.normalized;
  const std::uint64_t count = acc.count;
  if (count == 0) ctx.error(what, "count is 0");
  const std::uint64_t elem = static_cast<std::uint64_t>(ci.size) * static_cast<std::uint64_t>(nc);
  std::vector<double> out;

  if (acc.bufferView >= 0) {
    const auto [bytes, len] = view_bytes(ctx, acc.bufferView, what);
    const auto& bv = ctx.model.bufferViews[static_cast<std::size_t>(acc.bufferView)];
    const std::uint64_t stride = bv.byteStride != 0 ? bv.byteStride : elem;
    if (stride < elem) {
      ctx.error(what, "byteStride " + std::to_string(stride) + " < element size " + std::to_string(elem));
    }
    const std::uint64_t off = acc.byteOffset;
    if (off > len || (count - 1) > (len - off) / stride || (count - 1) * stride + elem > len - off) {
      ctx.error(what, "count " + std::to_string(count) + " x stride " + std::to_string(stride) + " from byteOffset " +
                          std::to_string(off) + " exceeds bufferViews[" + std::to_string(acc.bufferView) +
                          "] byteLength " + std::to_string(len));
    }
    out.resize(count * static_cast<std::uint64_t>(nc));
    for (std::uint64_t i = 0; i < count; ++i) {
      const std::uint8_t* e = bytes + off + i * stride;
      for (int c = 0; c < nc; ++c) out[i * static_cast<std::uint64_t>(nc) + static_cast<std::uint64_t>(c)] = decode(e + c * ci.size, acc.componentType);
    }
  } else {
    if (count * static_cast<std::uint64_t>(nc) > kMaxZeroFilled) {
      ctx.error(what, "count " + std::to_string(count) + " too large for an accessor without bufferView");
    }
    out.assign(count * static_cast<std::uint64_t>(nc), 0.0);
  }

  if (acc.sparse.isSparse) {
    const std::string sw = what + ".sparse";
    if (acc.sparse.count <= 0 || static_cast<std::uint64_t>(acc.sparse.count) > count) {
      ctx.error(sw, "count " + std::to_string(acc.sparse.count) + " not in [1, " + std::to_string(count) + "]");
    }
    const std::uint64_t sc = static_cast<std::uint64_t>(acc.sparse.count);
    const ComponentInfo ii = component_info(acc.sparse.indices.componentType);
    if ((ii.flag & (kU8 | kU16 | kU32)) == 0) {
      ctx.error(sw, "indices componentType " + std::to_string(acc.sparse.indices.componentType) + " is not unsigned");
    }
    const auto [ib, ilen] = view_bytes(ctx, acc.sparse.indices.bufferView, sw + ".indices");
    const auto [vb, vlen] = view_bytes(ctx, acc.sparse.values.bufferView, sw + ".values");
    const std::uint64_t ioff = acc.sparse.indices.byteOffset < 0 ? ilen + 1 : static_cast<std::uint64_t>(acc.sparse.indices.byteOffset);
    const std::uint64_t voff = acc.sparse.values.byteOffset < 0 ? vlen + 1 : static_cast<std::uint64_t>(acc.sparse.values.byteOffset);
    if (ioff > ilen || sc * static_cast<std::uint64_t>(ii.size) > ilen - ioff) {
      ctx.error(sw + ".indices", std::to_string(sc) + " indices exceed their buffer view");
    }
    if (voff > vlen || sc * elem > vlen - voff) ctx.error(sw + ".values", std::to_string(sc) + " values exceed their buffer view");
    for (std::uint64_t s = 0; s < sc; ++s) {
      const auto target = static_cast<std::uint64_t>(decode(ib + ioff + s * static_cast<std::uint64_t>(ii.size), acc.sparse.indices.componentType));
      if (target >= count) {
        ctx.error(sw + ".indices", "index " + std::to_string(target) + " at " + std::to_string(s) + " >= count " + std::to_string(count));
      }
      for (int c = 0; c < nc; ++c) {
        out[target * static_cast<std::uint64_t>(nc) + static_cast<std::uint64_t>(c)] =
            decode(vb + voff + s * elem + static_cast<std::uint64_t>(c * ci.size), acc.componentType);
      }
    }
  }
  return out;
}

}  // namespace

void Context::warn(const std::string& object, const std::string& what) {
  std::string w = at(object) + ": " + what;
  log::warn("{}", w);
  asset.warnings.push_back(std::move(w));
}

std::size_t accessor_count(const Context& ctx, int accessor, const std::string& object) {
  return get(ctx, accessor, object).count;
}

std::vector<float> read_floats(const Context& ctx, int accessor, int type, unsigned allowed, const std::string& object) {
  int ct = 0;
  bool normalized = false;
  const std::vector<double> raw = read_raw(ctx, accessor, type, allowed, object, ct, normalized);
  const std::string what = object + " (accessor " + std::to_string(accessor) + ")";
  if (ct != TINYGLTF_COMPONENT_TYPE_FLOAT && !normalized) {
    ctx.error(what, "integer components must be normalized here");
  }
  std::vector<float> out(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const double v = ct == TINYGLTF_COMPONENT_TYPE_FLOAT ? raw[i] : normalize(raw[i], ct);
    if (!std::isfinite(v)) {
      const int nc = num_components(type);
      ctx.error(what, "element " + std::to_string(i / static_cast<std::size_t>(nc)) + " is not finite (" +
                          (std::isnan(v) ? "NaN" : "infinity") + ")");
    }
    out[i] = static_cast<float>(v);
  }
  return out;
}

std::vector<std::uint32_t> read_uints(const Context& ctx, int accessor, int type, unsigned allowed,
                                      const std::string& object) {
  int ct = 0;
  bool normalized = false;
  const std::vector<double> raw = read_raw(ctx, accessor, type, allowed & (kU8 | kU16 | kU32), object, ct, normalized);
  std::vector<std::uint32_t> out(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) out[i] = static_cast<std::uint32_t>(raw[i]);
  return out;
}

}  // namespace persona::gltf
