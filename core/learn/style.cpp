#include "learn/style.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "util/error.h"
#include "util/fs.h"
#include "util/json_reader.h"

namespace plume::learn {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::vector<int> columnsOf(const std::vector<std::string>& chosen, const std::vector<std::string>& names,
                           const char* what) {
  std::vector<int> cols;
  for (const auto& c : chosen) {
    auto it = std::find(names.begin(), names.end(), c);
    if (it == names.end())
      throw InputError(fmt::format("the {} model needs feature '{}', which the exemplar frames lack", what, c),
                       {.key = c});
    cols.push_back(int(it - names.begin()));
  }
  return cols;
}

void clipRange(const std::vector<TrainingFrame>& frames, bool width, LinearScalarModel& m) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& f : frames)
    for (float v : width ? f.targets.strokeWidth : f.targets.strokeLength) {
      lo = std::min(lo, double(v));
      hi = std::max(hi, double(v));
    }
  m.clipMin = std::max(lo, 0.001);
  m.clipMax = std::max(hi, m.clipMin);
}

const char* searchName(KnnSearch s) {
  return s == KnnSearch::Exact ? "exact" : "approximate";
}

}  // namespace

void StyleSettings::validate() const {
  color.validate();
  selection.validate();
  if (ridge.maxIterations < 1) throw InputError("ridge max_iterations must be ≥ 1", {.key = "max_iterations"});
  if (!(ridge.tolerance >= 0.0)) throw InputError("ridge tolerance must be ≥ 0", {.key = "tolerance"});
}

std::vector<std::string> Style::requiredFeatures() const {
  std::vector<std::string> out;
  for (const auto& f : features) {
    auto has = [&](const std::vector<std::string>& v) { return std::find(v.begin(), v.end(), f) != v.end(); };
    if (has(color.features) || has(width.features) || has(length.features) || has(orientation.features))
      out.push_back(f);
  }
  return out;
}

Style trainStyle(const std::vector<TrainingFrame>& frames, const StyleSettings& settings,
                 const features::StandardizationStats& standardization, const RunContext& ctx,
                 const FeatureSelection* reuse, StyleTimings* timings) {
  const auto t0 = Clock::now();
  settings.validate();
  if (frames.empty()) throw InputError("cannot train a style without exemplar frames");
  const FeatureStack& first = frames.front().features;
  std::vector<const TrainingFrame*> ptrs;
  for (const auto& f : frames) {
    const ErrorContext ec{.frame = f.frame};
    f.features.validate(ec);
    f.targets.validate(ec);
    if (f.targets.width != f.features.width || f.targets.height != f.features.height)
      throw InputError(fmt::format("exemplar is {}×{} but its features are {}×{}", f.targets.width, f.targets.height,
                                   f.features.width, f.features.height),
                       ec);
    if (f.features.featureNames != first.featureNames)
      throw InputError("exemplar frames have different feature lists", ec);
    if (f.features.basisNames != first.basisNames) throw InputError("exemplar frames have different basis lists", ec);
    ptrs.push_back(&f);
  }
  Style s;
  s.features = first.featureNames;
  s.bases = first.basisNames;
  for (const auto& f : frames) s.learnFrames.push_back(f.frame);
  s.standardization = standardization;
  s.settings = settings;

  auto t = Clock::now();
  const int block = settings.selection.blockSize;
  const std::array<RegressionSums, kFolds> scalar = accumulateScalarSums(ptrs, block, ctx);
  const FoldedOrientationSums orient = accumulateOrientationSums(ptrs, block, ctx);
  ctx.report(0.3, "normal equations");
  double tSums = since(t);

  t = Clock::now();
  if (reuse) {
    s.selection = *reuse;
  } else {
    s.selection = selectFeatures(ptrs, scalar, orient, settings.color, settings.selection, ctx);
  }
  double tSel = since(t);
  ctx.report(0.7, "feature selection");

  t = Clock::now();
  RegressionSums total = scalar[0];
  for (int f = 1; f < kFolds; ++f) total += scalar[f];
  const std::vector<int> wc = columnsOf(s.selection.width.chosen, s.features, "width");
  s.width = fitBayesianRidge(total.select(wc), 0, settings.ridge);
  s.width.features = s.selection.width.chosen;
  clipRange(frames, true, s.width);
  const std::vector<int> lc = columnsOf(s.selection.length.chosen, s.features, "length");
  s.length = fitBayesianRidge(total.select(lc), 1, settings.ridge);
  s.length.features = s.selection.length.chosen;
  clipRange(frames, false, s.length);
  const std::vector<int> oc = columnsOf(s.selection.orientation.chosen, s.features, "orientation");
  s.sums.scalar = total;
  s.sums.orientation = orient.total();
  s.orientation = fitOrientationModel(s.sums.orientation, oc, s.selection.orientation.chosen, s.bases);
  double tFits = since(t);

  t = Clock::now();
  const std::vector<int> cc = columnsOf(s.selection.color.chosen, s.features, "colour");
  s.color = fitColorModel(ptrs, cc, s.selection.color.chosen, settings.color, ctx);
  double tColor = since(t);
  ctx.report(1.0, "style");
  if (timings) *timings = {tSums, tSel, tFits, tColor, since(t0)};
  return s;
}

namespace {

std::vector<std::string> without(const std::vector<std::string>& v, const std::vector<std::string>& drop) {
  std::vector<std::string> out;
  for (const auto& x : v)
    if (std::find(drop.begin(), drop.end(), x) == drop.end()) out.push_back(x);
  return out;
}

std::vector<std::string> absent(const std::vector<std::string>& used, const std::vector<std::string>& present) {
  std::vector<std::string> out;
  for (const auto& x : used)
    if (std::find(present.begin(), present.end(), x) == present.end()) out.push_back(x);
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "'" : ", '") + x + "'";
  return s;
}

/// The orientation sums restricted to the bases `keep` (indices into all bases).
OrientationSums basisSubset(const OrientationSums& all, const std::vector<int>& keep) {
  const int nb = int(keep.size());
  OrientationSums o(nb, all.P);
  o.n = all.n;
  o.yy = all.yy;
  auto pair = [](int a, int b, int n) {
    if (a > b) std::swap(a, b);
    return a * n - a * (a - 1) / 2 + (b - a);
  };
  for (int j = 0; j < nb; ++j) {
    o.r.row(j) = all.r.row(keep[j]);
    for (int jj = j; jj < nb; ++jj) o.m.row(pair(j, jj, nb)) = all.m.row(pair(keep[j], keep[jj], all.nb));
  }
  return o;
}

void noteRefit(AttributeSelection& a, const std::vector<std::string>& chosen, const std::vector<std::string>& missing) {
  a.chosen = chosen;
  a.note = fmt::format("refitted without {} (absent from the target shot){}{}", joined(missing),
                       a.note.empty() ? "" : "; ", a.note);
}

}  // namespace

StyleAdaptation adaptStyle(const Style& style, const std::vector<std::string>& featureNames,
                           const std::vector<std::string>& basisNames) {
  StyleAdaptation out{style, {}, {}, {}};
  Style& s = out.style;
  auto needSums = [&](const std::vector<std::string>& missing) {
    if (style.sums.empty())
      throw InputError(fmt::format("the target shot lacks {}, which the style uses, and the style (version {}) keeps "
                                   "no training sums to refit without it: retrain the style with this Plume",
                                   joined(missing), style.version),
                       {.key = missing.front()});
  };
  auto note = [&](const char* model, const std::vector<std::string>& missing) {
    out.warnings.push_back(
        fmt::format("the target shot lacks {}: the {} model was refitted without it", joined(missing), model));
    for (const auto& m : missing)
      if (std::find(out.missingFeatures.begin(), out.missingFeatures.end(), m) == out.missingFeatures.end() &&
          std::find(s.bases.begin(), s.bases.end(), m) == s.bases.end())
        out.missingFeatures.push_back(m);
  };
  for (bool width : {true, false}) {
    LinearScalarModel& m = width ? s.width : s.length;
    const std::vector<std::string> missing = absent(m.features, featureNames);
    if (missing.empty()) continue;
    needSums(missing);
    const std::vector<std::string> kept = without(m.features, missing);
    LinearScalarModel fit = fitBayesianRidge(style.sums.scalar.select(columnsOf(kept, s.features, "width")),
                                             width ? 0 : 1, s.settings.ridge);
    fit.features = kept;
    fit.clipMin = m.clipMin;
    fit.clipMax = m.clipMax;
    m = std::move(fit);
    noteRefit(width ? s.selection.width : s.selection.length, kept, missing);
    note(width ? "width" : "length", missing);
  }
  {
    const std::vector<std::string> missingF = absent(s.orientation.features, featureNames);
    const std::vector<std::string> missingB = absent(s.orientation.bases, basisNames);
    if (!missingF.empty() || !missingB.empty()) {
      std::vector<std::string> missing = missingF;
      missing.insert(missing.end(), missingB.begin(), missingB.end());
      needSums(missing);
      const std::vector<std::string> keptF = without(s.orientation.features, missingF);
      const std::vector<std::string> keptB = without(s.orientation.bases, missingB);
      if (keptB.empty())
        throw InputError(
            fmt::format("the target shot has none of the orientation model's bases ({})", joined(s.orientation.bases)),
            {.key = missingB.front()});
      const std::vector<int> basisCols = columnsOf(keptB, s.bases, "orientation");
      s.orientation = fitOrientationModel(basisSubset(style.sums.orientation, basisCols),
                                          columnsOf(keptF, s.features, "orientation"), keptF, keptB);
      if (!missingF.empty()) noteRefit(s.selection.orientation, keptF, missingF);
      note("orientation", missing);
      out.missingBases = missingB;
    }
  }
  {
    const std::vector<std::string> missing = absent(s.color.features, featureNames);
    if (!missing.empty()) {
      const std::vector<std::string> kept = without(s.color.features, missing);
      const int p = s.color.dims(), n = s.color.size();
      std::vector<int> cols;
      for (const auto& k : kept)
        cols.push_back(int(std::find(s.color.features.begin(), s.color.features.end(), k) - s.color.features.begin()));
      std::vector<float> points(std::size_t(n) * cols.size());
      for (int i = 0; i < n; ++i)
        for (std::size_t c = 0; c < cols.size(); ++c)
          points[std::size_t(i) * cols.size() + c] = s.color.points[std::size_t(i) * p + std::size_t(cols[c])];
      s.color.points = std::move(points);
      s.color.features = kept;
      s.color.rebuild();
      noteRefit(s.selection.color, kept, missing);
      note("colour", missing);
    }
  }
  return out;
}

// --- base64
// ---------------------------------------------------------------------------------

std::string base64Encode(const void* data, std::size_t size) {
  static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    out += tbl[v >> 18];
    out += tbl[(v >> 12) & 63];
    out += tbl[(v >> 6) & 63];
    out += tbl[v & 63];
  }
  if (i < size) {
    const unsigned v = (p[i] << 16) | (i + 1 < size ? p[i + 1] << 8 : 0);
    out += tbl[v >> 18];
    out += tbl[(v >> 12) & 63];
    out += i + 1 < size ? tbl[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::vector<unsigned char> base64Decode(const std::string& text) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  if (text.size() % 4 != 0) throw InputError("base64 text length is not a multiple of 4");
  std::vector<unsigned char> out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + k];
      if (c == '=' && i + 4 == text.size() && k >= 2) {
        v[k] = 0;
        ++pad;
      } else {
        if (pad) throw InputError("bad base64 padding");
        v[k] = val(c);
        if (v[k] < 0) throw InputError(fmt::format("bad base64 character at {}", i + k));
      }
    }
    const unsigned w = (v[0] << 18) | (v[1] << 12) | (v[2] << 6) | v[3];
    out.push_back((w >> 16) & 255);
    if (pad < 2) out.push_back((w >> 8) & 255);
    if (pad < 1) out.push_back(w & 255);
  }
  return out;
}

// --- JSON
// -----------------------------------------------------------------------------------

namespace {

using Json = nlohmann::json;
using Reader = plume::json::Reader;

Json selectionJson(const AttributeSelection& a) {
  Json imp = Json::array();
  for (const auto& f : a.importance)
    imp.push_back({{"name", f.name}, {"chosen", f.chosen}, {"candidate", f.candidate}, {"importance", f.importance}});
  return {{"selected", a.selected}, {"note", a.note},     {"baseline_error", a.baselineError},
          {"error", a.error},       {"chosen", a.chosen}, {"importance", imp}};
}

Json scalarJson(const LinearScalarModel& m) {
  std::vector<double> coef(m.coef.data(), m.coef.data() + m.coef.size());
  return {{"features", m.features}, {"coef", coef},         {"intercept", m.intercept},
          {"alpha", m.alpha},       {"lambda", m.lambda},   {"iterations", m.iterations},
          {"clip_min", m.clipMin},  {"clip_max", m.clipMax}};
}

std::vector<std::string> strings(const Reader& r) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < r.size(); ++i) out.push_back(r[i].string());
  return out;
}

AttributeSelection readSelection(const Reader& r) {
  AttributeSelection a;
  a.selected = r.at("selected").boolean();
  a.note = r.at("note").string();
  a.baselineError = r.at("baseline_error").number();
  a.error = r.at("error").number();
  a.chosen = strings(r.at("chosen"));
  const Reader imp = r.at("importance");
  for (std::size_t i = 0; i < imp.size(); ++i) {
    const Reader e = imp[i];
    a.importance.push_back(
        {e.at("name").string(), e.at("chosen").boolean(), e.at("candidate").boolean(), e.at("importance").number()});
    e.finish();
  }
  r.finish();
  return a;
}

LinearScalarModel readScalar(const Reader& r) {
  LinearScalarModel m;
  m.features = strings(r.at("features"));
  const std::vector<double> coef = r.at("coef").numbers();
  if (coef.size() != m.features.size()) r.at("coef").fail("needs one coefficient per feature");
  m.coef = Eigen::Map<const Eigen::VectorXd>(coef.data(), Eigen::Index(coef.size()));
  m.intercept = r.at("intercept").number();
  m.alpha = r.at("alpha").number();
  m.lambda = r.at("lambda").number();
  m.iterations = r.at("iterations").integer();
  m.clipMin = r.at("clip_min").number();
  m.clipMax = r.at("clip_max").number();
  if (!(m.clipMin <= m.clipMax)) r.at("clip_max").fail("clip_max is below clip_min");
  r.finish();
  return m;
}

template <typename T>
std::vector<T> readBlob(const Reader& r, std::size_t count) {
  std::vector<unsigned char> bytes;
  try {
    bytes = base64Decode(r.string());
  } catch (const InputError& e) {
    r.fail(e.message());
  }
  if (bytes.size() != count * sizeof(T))
    r.fail(fmt::format("holds {} bytes, expected {}", bytes.size(), count * sizeof(T)));
  std::vector<T> out(count);
  if (count) std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

/// A matrix as base64 float64 LE, row-major.
std::string matrixBlob(const Eigen::MatrixXd& m) {
  std::vector<double> v(std::size_t(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) v[std::size_t(r * m.cols() + c)] = m(r, c);
  return base64Encode(v.data(), v.size() * sizeof(double));
}

Eigen::MatrixXd readMatrix(const Reader& r, Eigen::Index rows, Eigen::Index cols) {
  const std::vector<double> v = readBlob<double>(r, std::size_t(rows * cols));
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index c = 0; c < cols; ++c) m(i, c) = v[std::size_t(i * cols + c)];
  return m;
}

Json sumsJson(const StyleTrainingSums& t) {
  const RegressionSums& a = t.scalar;
  const OrientationSums& o = t.orientation;
  return {{"scalar",
           {{"n", a.n},
            {"sx", matrixBlob(a.sx)},
            {"sy", matrixBlob(a.sy)},
            {"sxx", matrixBlob(a.sxx)},
            {"sxy", matrixBlob(a.sxy)},
            {"syy", matrixBlob(a.syy)}}},
          {"orientation",
           {{"nb", o.nb}, {"P", o.P}, {"n", o.n}, {"m", matrixBlob(o.m)}, {"r", matrixBlob(o.r)}, {"yy", o.yy}}}};
}

StyleTrainingSums readSums(const Reader& r, int d, int nb) {
  StyleTrainingSums t;
  const Reader a = r.at("scalar");
  t.scalar = RegressionSums(d, 2);
  t.scalar.n = a.at("n").number();
  t.scalar.sx = readMatrix(a.at("sx"), d, 1);
  t.scalar.sy = readMatrix(a.at("sy"), 2, 1);
  t.scalar.sxx = readMatrix(a.at("sxx"), d, d);
  t.scalar.sxy = readMatrix(a.at("sxy"), d, 2);
  t.scalar.syy = readMatrix(a.at("syy"), 2, 1);
  a.finish();
  const Reader o = r.at("orientation");
  if (o.at("nb").integer() != nb) o.at("nb").fail(fmt::format("must be the {} bases of the style", nb));
  if (o.at("P").integer() != d + 1) o.at("P").fail(fmt::format("must be 1 + the {} features of the style", d));
  t.orientation = OrientationSums(nb, d + 1);
  t.orientation.n = o.at("n").number();
  t.orientation.m = readMatrix(o.at("m"), t.orientation.m.rows(), t.orientation.m.cols());
  t.orientation.r = readMatrix(o.at("r"), nb, d + 1);
  t.orientation.yy = o.at("yy").number();
  o.finish();
  r.finish();
  return t;
}

void requireSubset(const Reader& r, const std::vector<std::string>& names, const std::vector<std::string>& of) {
  for (const auto& n : names)
    if (std::find(of.begin(), of.end(), n) == of.end()) r.fail(fmt::format("names '{}', which is not in the list", n));
}

}  // namespace

nlohmann::json styleToJson(const Style& s) {
  Json j;
  j["format"] = "plume-style";
  j["version"] = s.sums.empty() ? 1 : s.version;  // without sums the file is a version-1 file
  j["features"] = s.features;
  j["bases"] = s.bases;
  j["learn_frames"] = s.learnFrames;
  j["standardization"] = s.standardization;
  const StyleSettings& st = s.settings;
  j["settings"] = {{"color",
                    {{"k", st.color.k},
                     {"samples_per_exemplar", st.color.samplesPerExemplar},
                     {"search", searchName(st.color.search)},
                     {"max_leaves", st.color.maxLeaves}}},
                   {"selection",
                    {{"enabled", st.selection.enabled},
                     {"block_size", st.selection.blockSize},
                     {"relative_margin", st.selection.relativeMargin},
                     {"max_features", st.selection.maxFeatures},
                     {"color_train_samples", st.selection.colorTrainSamples},
                     {"color_queries", st.selection.colorQueries}}},
                   {"ridge",
                    {{"max_iterations", st.ridge.maxIterations},
                     {"tolerance", st.ridge.tolerance},
                     {"alpha_1", st.ridge.alpha1},
                     {"alpha_2", st.ridge.alpha2},
                     {"lambda_1", st.ridge.lambda1},
                     {"lambda_2", st.ridge.lambda2}}}};
  j["selection"] = {{"color", selectionJson(s.selection.color)},
                    {"width", selectionJson(s.selection.width)},
                    {"length", selectionJson(s.selection.length)},
                    {"orientation", selectionJson(s.selection.orientation)}};
  Json c = {{"features", s.color.features},
            {"k", s.color.k},
            {"search", searchName(s.color.search)},
            {"max_leaves", s.color.maxLeaves},
            {"count", s.color.size()},
            {"points", base64Encode(s.color.points.data(), s.color.points.size() * sizeof(float))},
            {"rgba", base64Encode(s.color.rgba.data(), s.color.rgba.size() * sizeof(float))}};
  if (s.color.hasLabels()) c["labels"] = base64Encode(s.color.labels.data(), s.color.labels.size() * sizeof(int));
  j["color"] = c;
  j["width"] = scalarJson(s.width);
  j["length"] = scalarJson(s.length);
  Json theta = Json::array();
  for (int r = 0; r < s.orientation.theta.rows(); ++r) {
    std::vector<double> row(s.orientation.theta.cols());
    for (int k = 0; k < s.orientation.theta.cols(); ++k) row[k] = s.orientation.theta(r, k);
    theta.push_back(row);
  }
  j["orientation"] = {{"features", s.orientation.features},
                      {"bases", s.orientation.bases},
                      {"theta", theta},
                      {"training_pixels", s.orientation.trainingPixels},
                      {"rank", s.orientation.rank}};
  if (!s.sums.empty()) j["training_sums"] = sumsJson(s.sums);
  return j;
}

Style styleFromJson(const nlohmann::json& j, const std::string& file) {
  const Reader r(j, file);
  if (!r.isObject()) r.fail("a style file is a JSON object");
  if (r.at("format").string() != "plume-style") r.at("format").fail("is not 'plume-style'");
  Style s;
  s.version = r.at("version").integer();
  if (s.version != kStyleVersion && s.version != 1)
    r.at("version").fail(
        fmt::format("style version {} is not supported (this Plume reads {})", s.version, kStyleVersion));
  s.features = strings(r.at("features"));
  s.bases = strings(r.at("bases"));
  const Reader lf = r.at("learn_frames");
  for (std::size_t i = 0; i < lf.size(); ++i) s.learnFrames.push_back(lf[i].integer());
  try {
    s.standardization = j.at("standardization").get<features::StandardizationStats>();
    r.ignore("standardization");
  } catch (const InputError& e) {
    throw InputError(e.message(), {.file = file, .key = "/standardization" + e.context().key});
  } catch (const nlohmann::json::exception& e) {
    throw InputError(e.what(), {.file = file, .key = "/standardization"});
  }
  {
    const Reader st = r.at("settings");
    const Reader c = st.at("color");
    s.settings.color.k = c.at("k").integer();
    s.settings.color.samplesPerExemplar = c.at("samples_per_exemplar").integer();
    s.settings.color.search =
        plume::json::choose(c.at("search"), {"exact", "approximate"}) == 0 ? KnnSearch::Exact : KnnSearch::Approximate;
    s.settings.color.maxLeaves = c.at("max_leaves").integer();
    c.finish();
    const Reader se = st.at("selection");
    s.settings.selection.enabled = se.at("enabled").boolean();
    s.settings.selection.blockSize = se.at("block_size").integer();
    s.settings.selection.relativeMargin = se.at("relative_margin").number();
    s.settings.selection.maxFeatures = se.at("max_features").integer();
    s.settings.selection.colorTrainSamples = se.at("color_train_samples").integer();
    s.settings.selection.colorQueries = se.at("color_queries").integer();
    se.finish();
    const Reader rg = st.at("ridge");
    s.settings.ridge.maxIterations = rg.at("max_iterations").integer();
    s.settings.ridge.tolerance = rg.at("tolerance").number();
    s.settings.ridge.alpha1 = rg.at("alpha_1").number();
    s.settings.ridge.alpha2 = rg.at("alpha_2").number();
    s.settings.ridge.lambda1 = rg.at("lambda_1").number();
    s.settings.ridge.lambda2 = rg.at("lambda_2").number();
    rg.finish();
    st.finish();
    try {
      s.settings.validate();
    } catch (const InputError& e) {
      throw InputError(e.message(), {.file = file, .key = "/settings/" + e.context().key});
    }
  }
  {
    const Reader se = r.at("selection");
    s.selection.color = readSelection(se.at("color"));
    s.selection.width = readSelection(se.at("width"));
    s.selection.length = readSelection(se.at("length"));
    s.selection.orientation = readSelection(se.at("orientation"));
    se.finish();
  }
  {
    const Reader c = r.at("color");
    s.color.features = strings(c.at("features"));
    requireSubset(c.at("features"), s.color.features, s.features);
    s.color.k = c.at("k").integer();
    if (s.color.k < 1 || s.color.k > 64) c.at("k").fail("k must be in 1..64");
    s.color.search =
        plume::json::choose(c.at("search"), {"exact", "approximate"}) == 0 ? KnnSearch::Exact : KnnSearch::Approximate;
    s.color.maxLeaves = c.at("max_leaves").integer();
    const int n = c.at("count").integer();
    if (n < 0) c.at("count").fail("must be ≥ 0");
    s.color.points = readBlob<float>(c.at("points"), std::size_t(n) * s.color.features.size());
    s.color.rgba = readBlob<float>(c.at("rgba"), std::size_t(n) * 4);
    if (c.has("labels")) s.color.labels = readBlob<int>(c.at("labels"), std::size_t(n));
    c.finish();
    s.color.rebuild();
  }
  s.width = readScalar(r.at("width"));
  requireSubset(r.at("width").at("features"), s.width.features, s.features);
  s.length = readScalar(r.at("length"));
  requireSubset(r.at("length").at("features"), s.length.features, s.features);
  {
    const Reader o = r.at("orientation");
    s.orientation.features = strings(o.at("features"));
    requireSubset(o.at("features"), s.orientation.features, s.features);
    s.orientation.bases = strings(o.at("bases"));
    requireSubset(o.at("bases"), s.orientation.bases, s.bases);
    const Reader th = o.at("theta");
    const int p1 = int(s.orientation.features.size()) + 1;
    if (th.size() != s.orientation.bases.size()) th.fail("needs one row per basis");
    s.orientation.theta.resize(Eigen::Index(th.size()), p1);
    for (std::size_t row = 0; row < th.size(); ++row) {
      const std::vector<double> v = th[row].numbers();
      if (int(v.size()) != p1) th[row].fail(fmt::format("needs {} coefficients (1 + features)", p1));
      for (int k = 0; k < p1; ++k) s.orientation.theta(Eigen::Index(row), k) = v[k];
    }
    s.orientation.trainingPixels = o.at("training_pixels").number();
    s.orientation.rank = o.at("rank").integer();
    o.finish();
  }
  if (s.version >= 2) s.sums = readSums(r.at("training_sums"), int(s.features.size()), int(s.bases.size()));
  r.finish();
  return s;
}

void saveStyle(const Style& style, const std::filesystem::path& path) {
  fs::writeTextAtomically(path, styleToJson(style).dump());
}

Style loadStyle(const std::filesystem::path& path) {
  const nlohmann::json j = plume::json::parseFile(path, plume::json::kStyleFile);
  return styleFromJson(j, path.string());
}

}  // namespace plume::learn
