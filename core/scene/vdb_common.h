#pragma once
/// Private to core/scene (includes OpenVDB): one-time library initialisation and conversions
/// between OpenVDB's row-vector matrices and glm's column-vector matrices.
///
/// OpenVDB maps index to world as w = i · M (row vector, translation in row 3); glm as
/// w = G · i (column vector, translation in column 3). With glm's G[column][row] indexing the
/// two agree element for element: G[a][b] = M(a, b).
#include <mutex>

#include <openvdb/openvdb.h>
#include <glm/glm.hpp>

namespace plume::scene::vdb_detail {

/// Calls openvdb::initialize() exactly once, from any thread.
inline void ensureOpenVdbInitialized() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

/// Calls f(typed grid) for the float/double/vec3s/vec3d grid types.
template <typename F>
void dispatch(const openvdb::GridBase& g, F&& f) {
  if (g.isType<openvdb::FloatGrid>()) {
    f(static_cast<const openvdb::FloatGrid&>(g));
  } else if (g.isType<openvdb::DoubleGrid>()) {
    f(static_cast<const openvdb::DoubleGrid&>(g));
  } else if (g.isType<openvdb::Vec3SGrid>()) {
    f(static_cast<const openvdb::Vec3SGrid&>(g));
  } else if (g.isType<openvdb::Vec3DGrid>()) {
    f(static_cast<const openvdb::Vec3DGrid&>(g));
  }
}

inline glm::dmat4 toGlm(const openvdb::math::Mat4d& m) {
  glm::dmat4 g(1.0);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) g[a][b] = m(a, b);
  return g;
}

inline openvdb::math::Mat4d toVdb(const glm::dmat4& g) {
  openvdb::math::Mat4d m;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) m(a, b) = g[a][b];
  return m;
}

}  // namespace plume::scene::vdb_detail
