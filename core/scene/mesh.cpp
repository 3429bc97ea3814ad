#include "scene/mesh.h"

#include <algorithm>
#include <optional>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <string_view>

#include "util/error.h"
#include "util/fs.h"

namespace plume::scene {

Box3 TriangleMesh::bounds() const {
  Box3 b;
  for (const auto& p : positions) b.extend(p);
  return b;
}

void TriangleMesh::transform(const glm::dmat4& m) {
  for (auto& p : positions) p = glm::dvec3(m * glm::dvec4(p, 1.0));
  const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(glm::dmat3(m)));
  for (auto& n : cornerNormals) {
    const glm::dvec3 t = normalMatrix * n;
    const double length = glm::length(t);
    n = length > 0.0 ? t / length : t;
  }
}

glm::dvec3 TriangleMesh::shadingNormal(std::uint32_t tri, const glm::dvec2& b, const glm::dvec3& geometric) const {
  if (cornerNormals.empty()) return geometric;
  const glm::dvec3 n = (1.0 - b.x - b.y) * cornerNormals[3 * std::size_t(tri)] +
                       b.x * cornerNormals[3 * std::size_t(tri) + 1] + b.y * cornerNormals[3 * std::size_t(tri) + 2];
  const double length = glm::length(n);
  if (!(length > 1e-12)) return geometric;
  return glm::dot(n, geometric) >= 0.0 ? n / length : -n / length;
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = std::uint32_t(positions.size());
  const bool normals = !cornerNormals.empty() || !other.cornerNormals.empty();
  if (normals && cornerNormals.empty())
    for (std::uint32_t t = 0; t < triangles.size(); ++t) cornerNormals.insert(cornerNormals.end(), 3, faceNormal(t));
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  for (const glm::uvec3& t : other.triangles) triangles.push_back(t + glm::uvec3(base));
  if (!normals) return;
  if (!other.cornerNormals.empty())
    cornerNormals.insert(cornerNormals.end(), other.cornerNormals.begin(), other.cornerNormals.end());
  else
    for (std::uint32_t t = 0; t < other.triangles.size(); ++t)
      cornerNormals.insert(cornerNormals.end(), 3, other.faceNormal(t));
}

glm::dvec3 TriangleMesh::faceNormal(std::uint32_t tri) const {
  const glm::uvec3 t = triangles[tri];
  const glm::dvec3 n = glm::cross(positions[t.y] - positions[t.x], positions[t.z] - positions[t.x]);
  const double length = glm::length(n);
  return length > 0.0 ? n / length : glm::dvec3(0.0);
}

// ------------------------------------------------------------------------------------------------
// OBJ

namespace {

/// Splits a line into whitespace-separated tokens (views into the line).
std::vector<std::string_view> tokenize(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

/// OBJ records Plume reads past: texture/normal data, grouping, materials, free-form geometry.
bool ignoredRecord(std::string_view kw) {
  static constexpr std::array<std::string_view, 22> kIgnored = {
      "vt",     "vp",  "o",    "g",    "s",    "usemtl", "mtllib", "l",    "p",    "mg",    "bevel",
      "cstype", "deg", "bmat", "step", "curv", "curv2", "surf",   "parm",   "trim", "hole", "end"};
  return std::find(kIgnored.begin(), kIgnored.end(), kw) != kIgnored.end();
}

/// from_chars rejects a leading '+', which some OBJ writers emit.
std::string_view withoutPlus(std::string_view s) {
  return s.size() > 1 && s[0] == '+' && s[1] != '-' ? s.substr(1) : s;
}

struct ObjFace {
  std::vector<long long> indices;  ///< zero-based after resolving negative indices
  std::vector<long long> normals;  ///< per vertex, zero-based; −1 where the vertex has none
  std::size_t line = 0;
};

/// A 1-based OBJ index (negative: relative to the `count` defined so far) as zero-based, or
/// nothing when it is malformed, 0, or reaches before the first.
std::optional<long long> objIndex(std::string_view text, long long count) {
  text = withoutPlus(text);
  long long index = 0;
  const auto [ptr, err] = std::from_chars(text.data(), text.data() + text.size(), index);
  if (text.empty() || err != std::errc() || ptr != text.data() + text.size() || index == 0) return std::nullopt;
  const long long resolved = index < 0 ? count + index : index - 1;
  if (resolved < 0) return std::nullopt;
  return resolved;
}

}  // namespace

namespace {

/// Fills mesh.cornerNormals from the faces' normal indices (in fan order, as the triangles
/// were made); a face without normals on every vertex gets its face normal.
void cornerNormalsOf(TriangleMesh& mesh, const std::vector<ObjFace>& faces, const std::vector<glm::dvec3>& normals) {
  mesh.cornerNormals.reserve(3 * mesh.triangles.size());
  std::uint32_t tri = 0;
  for (const ObjFace& face : faces) {
    const bool smooth = std::all_of(face.normals.begin(), face.normals.end(), [](long long n) { return n >= 0; });
    for (std::size_t k = 1; k + 1 < face.indices.size(); ++k, ++tri) {
      for (std::size_t c : {std::size_t(0), k, k + 1})
        mesh.cornerNormals.push_back(smooth ? normals[std::size_t(face.normals[c])] : mesh.faceNormal(tri));
    }
  }
}

}  // namespace

TriangleMesh loadObj(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError("OBJ file does not exist or is not a regular file", {.file = file});
  const std::string text = fs::readText(path);

  TriangleMesh mesh;
  std::vector<glm::dvec3> normals;  // the vn records
  std::vector<ObjFace> faces;
  std::size_t lineNo = 0;
  const bool hasBom = text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
                      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF;
  std::size_t pos = hasBom ? 3 : 0;  // skip a UTF-8 byte-order mark
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++lineNo;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const auto tokens = tokenize(line);
    if (tokens.empty()) continue;
    const std::string_view kw = tokens[0];
    auto fail = [&](const std::string& message) {
      throw InputError(fmt::format("line {}: {}", lineNo, message), {.file = file});
    };
    if (kw == "v") {
      if (tokens.size() < 4) fail(fmt::format("vertex needs 3 coordinates, found {}", tokens.size() - 1));
      glm::dvec3 p;
      for (int c = 0; c < 3; ++c) {
        const std::string_view tok = tokens[std::size_t(c) + 1];
        const std::string_view digits = withoutPlus(tok);
        double value = 0.0;
        const auto [ptr, err] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
        if (err != std::errc() || ptr != digits.data() + digits.size() || !std::isfinite(value))
          fail(fmt::format("malformed vertex coordinate '{}'", tok));
        p[c] = value;
      }
      mesh.positions.push_back(p);
    } else if (kw == "vn") {
      if (tokens.size() < 4) fail(fmt::format("normal needs 3 coordinates, found {}", tokens.size() - 1));
      glm::dvec3 n;
      for (int c = 0; c < 3; ++c) {
        const std::string_view digits = withoutPlus(tokens[std::size_t(c) + 1]);
        const auto [ptr, err] = std::from_chars(digits.data(), digits.data() + digits.size(), n[c]);
        if (err != std::errc() || ptr != digits.data() + digits.size() || !std::isfinite(n[c]))
          fail(fmt::format("malformed normal coordinate '{}'", tokens[std::size_t(c) + 1]));
      }
      const double length = glm::length(n);
      normals.push_back(length > 0.0 ? n / length : n);
    } else if (kw == "f") {
      if (tokens.size() < 4) fail(fmt::format("face needs at least 3 vertices, found {}", tokens.size() - 1));
      ObjFace face;
      face.line = lineNo;
      for (std::size_t t = 1; t < tokens.size(); ++t) {
        const std::string_view tok = tokens[t];
        const std::string_view vertex = withoutPlus(tok.substr(0, tok.find('/')));
        long long index = 0;
        const auto [ptr, err] = std::from_chars(vertex.data(), vertex.data() + vertex.size(), index);
        if (vertex.empty() || err != std::errc() || ptr != vertex.data() + vertex.size())
          fail(fmt::format("malformed face vertex '{}'", tok));
        if (index == 0) fail("face vertex index 0 (OBJ indices start at 1)");
        if (index < 0) {
          const long long resolved = static_cast<long long>(mesh.positions.size()) + index;
          if (resolved < 0)
            fail(fmt::format("relative vertex index {} reaches before the first vertex ({} defined)", index,
                             mesh.positions.size()));
          face.indices.push_back(resolved);
        } else {
          face.indices.push_back(index - 1);
        }
        // v//vn or v/vt/vn: the normal's index after the second slash. One that is missing or
        // not defined (some writers emit indices without vn records) leaves the face faceted.
        const std::size_t first = tok.find('/'), second = first == std::string_view::npos ? first : tok.find('/', first + 1);
        std::optional<long long> n;
        if (second != std::string_view::npos && second + 1 < tok.size())
          n = objIndex(tok.substr(second + 1), static_cast<long long>(normals.size()));
        face.normals.push_back(n && *n < static_cast<long long>(normals.size()) ? *n : -1);
      }
      faces.push_back(std::move(face));
    } else if (!ignoredRecord(kw)) {
      // Echo a short keyword only: a file that is not an OBJ (a text of anyone's) stays unquoted.
      const bool word = kw.size() <= 12 && std::all_of(kw.begin(), kw.end(), [](char c) {
                          return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                        });
      fail(word ? fmt::format("unknown OBJ record '{}'", kw)
                : std::string("not an OBJ record (is this an OBJ file?)"));
    }
  }

  const auto vertexCount = static_cast<long long>(mesh.positions.size());
  if (vertexCount > static_cast<long long>(std::numeric_limits<std::uint32_t>::max()))
    throw InputError("OBJ file has more vertices than Plume indexes (2^32)", {.file = file});
  for (const ObjFace& face : faces) {
    for (long long index : face.indices)
      if (index >= vertexCount)
        throw InputError(
            fmt::format("line {}: face refers to vertex {} but the file defines {}", face.line, index + 1, vertexCount),
            {.file = file});
    for (std::size_t k = 1; k + 1 < face.indices.size(); ++k)
      mesh.triangles.push_back(glm::uvec3(std::uint32_t(face.indices[0]), std::uint32_t(face.indices[k]),
                                          std::uint32_t(face.indices[k + 1])));
  }
  if (!normals.empty()) cornerNormalsOf(mesh, faces, normals);
  if (mesh.triangles.empty())
    throw InputError(fmt::format("OBJ file has no faces ({} vertices)", vertexCount), {.file = file});
  return mesh;
}

void saveObj(const std::filesystem::path& path, const TriangleMesh& mesh) {
  std::string out = "# written by Plume\n";
  out.reserve(out.size() + mesh.positions.size() * 48 + mesh.triangles.size() * 24);
  for (const auto& p : mesh.positions) out += fmt::format("v {} {} {}\n", p.x, p.y, p.z);
  for (const auto& t : mesh.triangles) out += fmt::format("f {} {} {}\n", t.x + 1, t.y + 1, t.z + 1);
  fs::writeTextAtomically(path, out);
}

// ------------------------------------------------------------------------------------------------
// Curvature (Meyer et al. 2003)

namespace {

/// Union–find over triangle corners (path halving).
struct CornerSets {
  std::vector<std::uint32_t> parent;
  explicit CornerSets(std::size_t n) : parent(n) {
    for (std::size_t i = 0; i < n; ++i) parent[i] = std::uint32_t(i);
  }
  std::uint32_t find(std::uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

/// Welded vertex of each vertex: the smallest index at the same position.
std::vector<std::uint32_t> weldIdentical(const std::vector<glm::dvec3>& positions) {
  std::vector<std::uint32_t> order(positions.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::uint32_t(i);
  auto less = [&](std::uint32_t a, std::uint32_t b) {
    const glm::dvec3 &p = positions[a], &q = positions[b];
    if (p.x != q.x) return p.x < q.x;
    if (p.y != q.y) return p.y < q.y;
    if (p.z != q.z) return p.z < q.z;
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::uint32_t> rep(positions.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const bool same = k > 0 && positions[order[k]] == positions[order[k - 1]];
    rep[order[k]] = same ? rep[order[k - 1]] : order[k];
  }
  return rep;
}

}  // namespace

glm::dvec2 MeshCurvature::at(std::uint32_t tri, const glm::dvec2& b) const {
  const std::size_t c = 3 * std::size_t(tri);
  if (c + 2 >= mean.size()) return glm::dvec2(0.0);
  const double w0 = 1.0 - b.x - b.y;
  return {w0 * gaussian[c] + b.x * gaussian[c + 1] + b.y * gaussian[c + 2],
          w0 * mean[c] + b.x * mean[c + 1] + b.y * mean[c + 2]};
}

void MeshCurvature::append(const MeshCurvature& o) {
  mean.insert(mean.end(), o.mean.begin(), o.mean.end());
  gaussian.insert(gaussian.end(), o.gaussian.begin(), o.gaussian.end());
  vertexMean.insert(vertexMean.end(), o.vertexMean.begin(), o.vertexMean.end());
  vertexGaussian.insert(vertexGaussian.end(), o.vertexGaussian.begin(), o.vertexGaussian.end());
  vertexInterior.insert(vertexInterior.end(), o.vertexInterior.begin(), o.vertexInterior.end());
}

MeshCurvature estimateCurvature(const TriangleMesh& mesh, double creaseAngleDeg) {
  if (!(creaseAngleDeg >= 0.0 && creaseAngleDeg <= 180.0))
    throw InputError(fmt::format("curvature crease angle {}° is outside [0, 180]", creaseAngleDeg));
  const std::size_t nv = mesh.positions.size(), nt = mesh.triangles.size();
  MeshCurvature out;
  out.mean.assign(3 * nt, 0.0f);
  out.gaussian.assign(3 * nt, 0.0f);
  out.vertexMean.assign(nv, 0.0f);
  out.vertexGaussian.assign(nv, 0.0f);
  out.vertexInterior.assign(nv, 0);
  if (nt == 0) return out;

  const std::vector<std::uint32_t> rep = weldIdentical(mesh.positions);
  std::vector<glm::uvec3> tris(nt);
  std::vector<glm::dvec3> faceCross(nt);  // |cross| = 2 × area, along the winding normal
  std::vector<std::uint8_t> valid(nt, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    const glm::uvec3 o = mesh.triangles[t];
    if (o.x >= nv || o.y >= nv || o.z >= nv)
      throw InputError(fmt::format("triangle {} refers to a vertex beyond the mesh's {} vertices", t, nv));
    const glm::uvec3 w(rep[o.x], rep[o.y], rep[o.z]);
    tris[t] = w;
    faceCross[t] = glm::cross(mesh.positions[w.y] - mesh.positions[w.x], mesh.positions[w.z] - mesh.positions[w.x]);
    const double len = glm::length(faceCross[t]);
    valid[t] = w.x != w.y && w.y != w.z && w.x != w.z && len > 0.0 && std::isfinite(len) ? 1 : 0;
  }

  // Edges as (key, corner of the edge's first vertex in winding order).
  struct EdgeUse {
    std::uint64_t key;
    std::uint32_t tri;
    std::uint8_t from;  ///< corner index (0..2) of the edge's start in the triangle's winding
    bool forward;       ///< the winding runs from the smaller to the larger vertex index
  };
  std::vector<EdgeUse> edges;
  edges.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    if (!valid[t]) continue;
    for (std::uint8_t c = 0; c < 3; ++c) {
      const std::uint32_t a = tris[t][c], b = tris[t][(c + 1) % 3];
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      edges.push_back({key, std::uint32_t(t), c, a < b});
    }
  }
  std::sort(edges.begin(), edges.end(),
            [](const EdgeUse& x, const EdgeUse& y) { return x.key != y.key ? x.key < y.key : x.tri < y.tri; });

  const double cosCrease = std::cos(creaseAngleDeg * std::numbers::pi / 180.0);
  CornerSets sets(3 * nt);
  std::vector<std::uint8_t> cut(nv, 0);  // vertex touches a boundary, crease or non-manifold edge
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    const auto a = std::uint32_t(edges[i].key >> 32), b = std::uint32_t(edges[i].key & 0xffffffffu);
    bool smooth = false;
    if (j - i == 2 && edges[i].forward != edges[i + 1].forward) {
      const glm::dvec3 n1 = glm::normalize(faceCross[edges[i].tri]);
      const glm::dvec3 n2 = glm::normalize(faceCross[edges[i + 1].tri]);
      smooth = glm::dot(n1, n2) >= cosCrease;
    }
    if (smooth) {
      // Join the corners at a and at b of the two triangles.
      for (std::uint32_t v : {a, b}) {
        std::uint32_t corners[2];
        for (int k = 0; k < 2; ++k) {
          const EdgeUse& e = edges[i + std::size_t(k)];
          const glm::uvec3 w = tris[e.tri];
          const std::uint8_t c = w[e.from] == v ? e.from : std::uint8_t((e.from + 1) % 3);
          corners[k] = 3 * e.tri + c;
        }
        sets.unite(corners[0], corners[1]);
      }
    } else {
      cut[a] = cut[b] = 1;
    }
    i = j;
  }

  // Interior vertices: no cut edge and one corner group.
  std::vector<std::int64_t> group(nv, -1);
  std::vector<std::uint8_t> interior(nv, 1);
  for (std::size_t t = 0; t < nt; ++t) {
    if (!valid[t]) continue;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = tris[t][c];
      const std::uint32_t root = sets.find(std::uint32_t(3 * t + std::size_t(c)));
      if (group[v] < 0)
        group[v] = root;
      else if (group[v] != std::int64_t(root))
        interior[v] = 0;
    }
  }
  for (std::size_t v = 0; v < nv; ++v)
    if (cut[v] || group[v] < 0) interior[v] = 0;

  // Meyer's operators accumulated per triangle.
  std::vector<double> area(nv, 0.0), angleSum(nv, 0.0);
  std::vector<glm::dvec3> laplace(nv, glm::dvec3(0.0)), normal(nv, glm::dvec3(0.0));
  for (std::size_t t = 0; t < nt; ++t) {
    if (!valid[t]) continue;
    const glm::uvec3 w = tris[t];
    const glm::dvec3 x[3] = {mesh.positions[w.x], mesh.positions[w.y], mesh.positions[w.z]};
    const double doubleArea = glm::length(faceCross[t]);
    double cot[3], angle[3];
    for (int c = 0; c < 3; ++c) {
      const glm::dvec3 u = x[(c + 1) % 3] - x[c], v = x[(c + 2) % 3] - x[c];
      const double d = glm::dot(u, v);
      cot[c] = d / doubleArea;  // cos / sin with |u × v| = 2 × area
      angle[c] = std::atan2(doubleArea, d);
    }
    const double right = 0.5 * std::numbers::pi;
    const bool obtuse = angle[0] > right || angle[1] > right || angle[2] > right;
    for (int c = 0; c < 3; ++c) {
      const int j = (c + 1) % 3, k = (c + 2) % 3;
      const std::uint32_t v = w[c];
      const glm::dvec3 eij = x[c] - x[j], eik = x[c] - x[k];
      // Edge ij is opposite corner k, edge ik opposite corner j.
      laplace[v] += cot[k] * eij + cot[j] * eik;
      angleSum[v] += angle[c];
      normal[v] += faceCross[t];
      if (!obtuse)
        area[v] += 0.125 * (glm::dot(eij, eij) * cot[k] + glm::dot(eik, eik) * cot[j]);
      else
        area[v] += angle[c] > right ? 0.25 * doubleArea : 0.125 * doubleArea;
    }
  }
  const double twoPi = 2.0 * std::numbers::pi;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!interior[v] || !(area[v] > 0.0) || !(glm::length(normal[v]) > 0.0)) {
      interior[v] = 0;
      continue;
    }
    const glm::dvec3 k = laplace[v] / (2.0 * area[v]);
    const double h = 0.5 * glm::dot(k, glm::normalize(normal[v]));
    const double g = (twoPi - angleSum[v]) / area[v];
    if (!std::isfinite(h) || !std::isfinite(g)) {
      interior[v] = 0;
      continue;
    }
    out.vertexMean[v] = float(h);
    out.vertexGaussian[v] = float(g);
    out.vertexInterior[v] = 1;
  }

  // Corner groups that are not a whole interior fan: mean of the interior vertices of their
  // triangles (each counted once per triangle corner it appears in).
  std::vector<double> groupMean(3 * nt, 0.0), groupGauss(3 * nt, 0.0), groupCount(3 * nt, 0.0);
  for (std::size_t t = 0; t < nt; ++t) {
    if (!valid[t]) continue;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = tris[t][c];
      if (out.vertexInterior[v]) continue;
      const std::uint32_t root = sets.find(std::uint32_t(3 * t + std::size_t(c)));
      for (int o = 1; o < 3; ++o) {
        const std::uint32_t u = tris[t][(c + o) % 3];
        if (!out.vertexInterior[u]) continue;
        groupMean[root] += out.vertexMean[u];
        groupGauss[root] += out.vertexGaussian[u];
        groupCount[root] += 1.0;
      }
    }
  }
  for (std::size_t t = 0; t < nt; ++t) {
    if (!valid[t]) continue;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = tris[t][c];
      const std::size_t corner = 3 * t + std::size_t(c);
      if (out.vertexInterior[v]) {
        out.mean[corner] = out.vertexMean[v];
        out.gaussian[corner] = out.vertexGaussian[v];
        continue;
      }
      const std::uint32_t root = sets.find(std::uint32_t(corner));
      if (groupCount[root] > 0.0) {
        out.mean[corner] = float(groupMean[root] / groupCount[root]);
        out.gaussian[corner] = float(groupGauss[root] / groupCount[root]);
      }
    }
  }
  // Duplicates of a welded vertex report its values.
  for (std::size_t v = 0; v < nv; ++v) {
    out.vertexMean[v] = out.vertexMean[rep[v]];
    out.vertexGaussian[v] = out.vertexGaussian[rep[v]];
    out.vertexInterior[v] = out.vertexInterior[rep[v]];
  }
  return out;
}

// ------------------------------------------------------------------------------------------------
// BVH

namespace {

constexpr int kBins = 16;
constexpr std::uint32_t kMaxLeafSize = 4;
constexpr int kMaxDepth = 60;
constexpr int kStackSize = 64;
constexpr double kTraversalCost = 1.0;  ///< relative to one triangle test

struct Bounds {
  glm::dvec3 lo{std::numeric_limits<double>::infinity()};
  glm::dvec3 hi{-std::numeric_limits<double>::infinity()};
  void extend(const glm::dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void extend(const Bounds& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  double area() const {
    const glm::dvec3 d = hi - lo;
    if (d.x < 0.0 || d.y < 0.0 || d.z < 0.0) return 0.0;
    return 2.0 * (d.x * d.y + d.y * d.z + d.z * d.x);
  }
};

struct BuildTask {
  std::uint32_t begin, end;
  std::uint32_t parent;  ///< node whose right child this is (unused for the root)
  int depth;
  bool isRight;
};

/// Möller–Trumbore; returns t (or a negative value when missed) and the barycentrics.
inline bool intersectTriangle(const Ray& ray, const glm::dvec3& v0, const glm::dvec3& e1, const glm::dvec3& e2,
                              double tMin, double tMax, double& t, double& u, double& v) {
  const glm::dvec3 p = glm::cross(ray.dir, e2);
  const double det = glm::dot(e1, p);
  if (det == 0.0 || !std::isfinite(det)) return false;
  const double inv = 1.0 / det;
  const glm::dvec3 s = ray.origin - v0;
  u = glm::dot(s, p) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const glm::dvec3 q = glm::cross(s, e1);
  v = glm::dot(ray.dir, q) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  t = glm::dot(e2, q) * inv;
  return t > tMin && t < tMax;
}

}  // namespace

Bvh::Bvh(const TriangleMesh& mesh) {
  build(mesh);
}

void Bvh::build(const TriangleMesh& mesh) {
  const auto n = static_cast<std::uint32_t>(mesh.triangles.size());
  if (n == 0) return;
  const auto vertexCount = mesh.positions.size();
  std::vector<Bounds> triBounds(n);
  std::vector<glm::dvec3> centroid(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const glm::uvec3 t = mesh.triangles[i];
    if (t.x >= vertexCount || t.y >= vertexCount || t.z >= vertexCount)
      throw InputError(fmt::format("triangle {} refers to a vertex beyond the mesh's {} vertices", i, vertexCount));
    for (int k = 0; k < 3; ++k) triBounds[i].extend(mesh.positions[t[k]]);
    centroid[i] = 0.5 * (triBounds[i].lo + triBounds[i].hi);
  }
  triIndex_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) triIndex_[i] = i;
  nodes_.reserve(2 * std::size_t(n) / kMaxLeafSize + 1);

  std::vector<BuildTask> stack;
  stack.push_back({0, n, 0, 0, false});
  while (!stack.empty()) {
    const BuildTask task = stack.back();
    stack.pop_back();
    const auto nodeIndex = static_cast<std::uint32_t>(nodes_.size());
    if (task.isRight) nodes_[task.parent].first = nodeIndex;
    nodes_.push_back({});

    Bounds box, centroidBox;
    for (std::uint32_t i = task.begin; i < task.end; ++i) {
      box.extend(triBounds[triIndex_[i]]);
      centroidBox.extend(centroid[triIndex_[i]]);
    }
    nodes_[nodeIndex].lo = box.lo;
    nodes_[nodeIndex].hi = box.hi;
    const std::uint32_t count = task.end - task.begin;
    auto makeLeaf = [&] {
      nodes_[nodeIndex].first = task.begin;
      nodes_[nodeIndex].count = count;
    };
    if (count <= 2 || task.depth >= kMaxDepth) {
      makeLeaf();
      continue;
    }

    // Binned SAH over the three axes of the centroid box.
    double bestCost = std::numeric_limits<double>::infinity();
    int bestAxis = -1, bestSplit = 0;
    const glm::dvec3 extent = centroidBox.hi - centroidBox.lo;
    for (int axis = 0; axis < 3; ++axis) {
      if (!(extent[axis] > 0.0)) continue;
      const double scale = kBins / extent[axis];
      Bounds bins[kBins];
      std::uint32_t binCount[kBins] = {};
      for (std::uint32_t i = task.begin; i < task.end; ++i) {
        const std::uint32_t tri = triIndex_[i];
        const int b = std::min(kBins - 1, int((centroid[tri][axis] - centroidBox.lo[axis]) * scale));
        bins[b].extend(triBounds[tri]);
        ++binCount[b];
      }
      double rightArea[kBins];
      std::uint32_t rightCount[kBins];
      Bounds acc;
      std::uint32_t accCount = 0;
      for (int b = kBins - 1; b > 0; --b) {
        acc.extend(bins[b]);
        accCount += binCount[b];
        rightArea[b] = acc.area();
        rightCount[b] = accCount;
      }
      acc = Bounds{};
      accCount = 0;
      for (int b = 0; b < kBins - 1; ++b) {
        acc.extend(bins[b]);
        accCount += binCount[b];
        if (accCount == 0 || rightCount[b + 1] == 0) continue;
        const double cost = acc.area() * accCount + rightArea[b + 1] * rightCount[b + 1];
        if (cost < bestCost) {
          bestCost = cost;
          bestAxis = axis;
          bestSplit = b;
        }
      }
    }
    const double leafCost = box.area() * count;
    const double splitCost = box.area() * kTraversalCost + bestCost;
    if (bestAxis < 0 || (count <= kMaxLeafSize && splitCost >= leafCost)) {
      makeLeaf();
      continue;
    }
    const double scale = kBins / extent[bestAxis];
    const auto middle =
        std::partition(triIndex_.begin() + task.begin, triIndex_.begin() + task.end, [&](std::uint32_t tri) {
          const int b = std::min(kBins - 1, int((centroid[tri][bestAxis] - centroidBox.lo[bestAxis]) * scale));
          return b <= bestSplit;
        });
    const auto mid = static_cast<std::uint32_t>(middle - triIndex_.begin());
    // Right child is built after the whole left subtree, which starts at nodeIndex + 1.
    stack.push_back({mid, task.end, nodeIndex, task.depth + 1, true});
    stack.push_back({task.begin, mid, nodeIndex, task.depth + 1, false});
  }

  v0_.resize(n);
  e1_.resize(n);
  e2_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const glm::uvec3 t = mesh.triangles[triIndex_[i]];
    v0_[i] = mesh.positions[t.x];
    e1_[i] = mesh.positions[t.y] - mesh.positions[t.x];
    e2_[i] = mesh.positions[t.z] - mesh.positions[t.x];
  }
}

template <bool AnyHit>
bool Bvh::traverse(const Ray& ray, double tMin, double tMax, RayHit* hit) const {
  if (nodes_.empty()) return false;
  glm::dvec3 invDir;
  for (int c = 0; c < 3; ++c) {
    const double d = ray.dir[c];
    invDir[c] = std::abs(d) > 1e-300 ? 1.0 / d : std::copysign(1e300, d);
  }
  // Slab test padded by a few ulps (Ize 2013) so hits on a box face are not lost to rounding.
  constexpr double kPad = 1.0 + 4.0 * std::numeric_limits<double>::epsilon();
  auto boxEntry = [&](const Node& node, double tFar) {
    const glm::dvec3 t0 = (node.lo - ray.origin) * invDir;
    const glm::dvec3 t1 = (node.hi - ray.origin) * invDir;
    const glm::dvec3 tn = glm::min(t0, t1);
    const glm::dvec3 tf = glm::max(t0, t1);
    const double enter = std::max({tn.x, tn.y, tn.z, tMin});
    const double exit = std::min({tf.x, tf.y, tf.z}) * kPad;
    return (enter <= exit && enter < tFar) ? enter : std::numeric_limits<double>::infinity();
  };

  double best = tMax;
  bool found = false;
  std::uint32_t bestTri = 0;
  double bestU = 0.0, bestV = 0.0;
  std::uint32_t stack[kStackSize];
  int top = 0;
  std::uint32_t current = 0;
  if (!std::isfinite(boxEntry(nodes_[0], best))) return false;
  while (true) {
    const Node& node = nodes_[current];
    if (node.count > 0) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
        double t, u, v;
        if (intersectTriangle(ray, v0_[i], e1_[i], e2_[i], tMin, best, t, u, v)) {
          if constexpr (AnyHit) return true;
          best = t;
          bestTri = i;
          bestU = u;
          bestV = v;
          found = true;
        }
      }
    } else {
      std::uint32_t left = current + 1, right = node.first;
      double tl = boxEntry(nodes_[left], best);
      double tr = boxEntry(nodes_[right], best);
      if (tr < tl) {
        std::swap(left, right);
        std::swap(tl, tr);
      }
      if (std::isfinite(tl)) {
        if (std::isfinite(tr)) stack[top++] = right;
        current = left;
        continue;
      }
    }
    // Pop the next subtree whose box may still be closer than the best hit.
    bool next = false;
    while (top > 0) {
      const std::uint32_t candidate = stack[--top];
      if (std::isfinite(boxEntry(nodes_[candidate], best))) {
        current = candidate;
        next = true;
        break;
      }
    }
    if (!next) break;
  }
  if (found && hit) {
    hit->t = best;
    hit->triangle = triIndex_[bestTri];
    hit->barycentric = {bestU, bestV};
    glm::dvec3 n = glm::normalize(glm::cross(e1_[bestTri], e2_[bestTri]));
    if (glm::dot(n, ray.dir) > 0.0) n = -n;
    hit->normal = n;
  }
  return found;
}

std::optional<RayHit> Bvh::intersect(const Ray& ray, double tMin, double tMax) const {
  RayHit hit;
  if (!traverse<false>(ray, tMin, tMax, &hit)) return std::nullopt;
  return hit;
}

bool Bvh::occluded(const Ray& ray, double tMin, double tMax) const {
  return traverse<true>(ray, tMin, tMax, nullptr);
}

}  // namespace plume::scene
