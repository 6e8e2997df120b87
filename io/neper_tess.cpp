/// @file neper_tess.cpp
/// Reader and writer of Neper `.tess` files (format 3.x).
///
/// The reader tokenises the whole file (whitespace-separated tokens, each with its 1-based line),
/// parses the sections in any order into raw records, then validates every cross-reference against
/// the counts, so a diagnostic can always point at the offending token. The records become plain
/// cells; their geometry (face matching and orientation, grain volumes, boundary tags, domain) is
/// engine/geometry's build_tessellation.

#include "io/neper_tess.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "engine/core/diagnostics.hpp"

namespace gbm::io {

using geometry::loop_centre;
using geometry::loop_normal;
namespace {

using geometry::Boundary;
using geometry::DomainKind;
using geometry::ImportedCells;
using geometry::SignedFace;
using geometry::Tessellation;

// ---------------------------------------------------------------------------------------------
// Tokens

struct Token {
  std::string text;
  int line = 0;
};

bool is_section(const std::string& s) {
  return s.size() > 2 && s[0] == '*' && s[1] == '*';
}
bool is_subsection(const std::string& s) {
  return s.size() > 1 && s[0] == '*' && s[1] != '*';
}
bool is_keyword(const std::string& s) {
  return !s.empty() && s[0] == '*';
}

/// The tokens of a file and a cursor over them; every failure names the file and the line.
class TokenStream {
 public:
  TokenStream(std::string path, std::vector<Token> tokens, int last_line)
      : path_(std::move(path)), tokens_(std::move(tokens)), last_line_(last_line) {}

  bool done() const { return pos_ >= tokens_.size(); }
  const Token& peek() const { return tokens_[pos_]; }
  void set_section(std::string section) { section_ = std::move(section); }

  /// The next token; `what` says what was expected if the file ends here.
  const Token& next(const std::string& what) {
    if (done()) {
      if (section_.empty()) fail_at_end("file ends early: expected " + what);
      fail_at_end("file ends inside " + section_ + ": expected " + what);
    }
    return tokens_[pos_++];
  }

  /// The next token as an integer; `what` names it ("the vertex count").
  long long next_integer(const std::string& what) {
    const Token& t = next(what);
    long long value = 0;
    const char* first = t.text.data();
    const char* last = first + t.text.size();
    if (first != last && *first == '+') ++first;
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || ptr != last) fail(t, "expected an integer: " + what);
    return value;
  }

  /// The next token as a count (a non-negative integer).
  std::size_t next_count(const std::string& what) {
    const long long value = next_integer(what);
    if (value < 0) fail(tokens_[pos_ - 1], "expected a non-negative count: " + what);
    return static_cast<std::size_t>(value);
  }

  /// The next token as a count of records, which the rest of the file must have room for, a
  /// token each at least: a declared count is checked against the file before anything is
  /// allocated for it (a count of 1e9 in a small file is refused, not an out-of-memory). A count
  /// within that bound but beyond what the file holds ends as "file ends inside".
  std::size_t next_record_count(const std::string& what) {
    const std::size_t value = next_count(what);
    check_room(value, last(), what);
    return value;
  }

  /// Fails at `at` unless the tokens left could hold `count` records.
  void check_room(std::size_t count, const Token& at, const std::string& what) const {
    const std::size_t left = tokens_.size() - pos_;
    if (count <= left) return;
    fail(at, "declares " + std::to_string(count) + " for " + what + ", more records than the " +
                 std::to_string(left) + " tokens left in the file");
  }

  /// The next token as a finite real number.
  double next_real(const std::string& what) {
    const Token& t = next(what);
    double value = 0.0;
    const char* first = t.text.data();
    const char* last = first + t.text.size();
    if (first != last && *first == '+') ++first;
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || ptr != last || !std::isfinite(value)) {
      fail(t, "expected a real number: " + what);
    }
    return value;
  }

  /// The token just read.
  const Token& last() const { return tokens_[pos_ - 1]; }

  /// Skips tokens up to (not including) the next one for which `stop` holds.
  template <typename Stop>
  void skip_until(Stop stop) {
    while (!done() && !stop(peek().text)) ++pos_;
  }

  [[noreturn]] void fail(const Token& t, const std::string& message) const {
    Diagnostic d;
    d.file = path_;
    d.line = t.line;
    d.value = t.text;
    d.message = message;
    throw InputError(std::move(d));
  }

  [[noreturn]] void fail_at_end(const std::string& message) const {
    Diagnostic d;
    d.file = path_;
    d.line = std::max(last_line_, 1);
    d.message = message;
    throw InputError(std::move(d));
  }

 private:
  std::string path_;
  std::vector<Token> tokens_;
  int last_line_ = 0;
  std::size_t pos_ = 0;
  std::string section_;
};

TokenStream tokenise(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Diagnostic d;
    d.file = path;
    d.message = "cannot open file (expected a readable Neper .tess file)";
    throw InputError(std::move(d));
  }
  std::vector<Token> tokens;
  std::string line_text;
  int line = 0;
  while (std::getline(in, line_text)) {
    ++line;
    std::size_t i = 0;
    while (i < line_text.size()) {
      while (i < line_text.size() && std::isspace(static_cast<unsigned char>(line_text[i]))) ++i;
      std::size_t j = i;
      while (j < line_text.size() && !std::isspace(static_cast<unsigned char>(line_text[j]))) ++j;
      if (j > i) tokens.push_back({line_text.substr(i, j - i), line});
      i = j;
    }
  }
  if (in.bad()) {
    Diagnostic d;
    d.file = path;
    d.line = line;
    d.message = "cannot read file (an I/O error occurred)";
    throw InputError(std::move(d));
  }
  return TokenStream(path, std::move(tokens), line);
}

// ---------------------------------------------------------------------------------------------
// Raw records, as written in the file (1-based ids, not yet cross-checked)

struct IdRef {
  long long id = 0;
  Token token;
};

struct RawFace {
  std::vector<IdRef> vertices;
  std::vector<IdRef> edges;
  Token id_token;
};

struct RawPolyhedron {
  std::vector<IdRef> faces;
  Token id_token;
};

struct RawSeed {
  Eigen::Vector3d position;
  double weight = 0.0;
};

struct RawTess {
  std::set<std::string> seen;  ///< section names already read
  Token end_token;

  bool has_cells = false;
  std::size_t cell_count = 0;
  Token cell_count_token;
  std::vector<std::optional<RawSeed>> seeds;  ///< empty when there is no *seed
  Token seed_token;

  std::vector<std::optional<Eigen::Vector3d>> vertices;
  bool has_edges = false;
  std::vector<std::optional<std::pair<IdRef, IdRef>>> edges;
  std::vector<std::optional<RawFace>> faces;
  std::vector<std::optional<RawPolyhedron>> polyhedra;
  std::string domain_type;
};

std::string range_text(std::size_t n) {
  return "between 1 and " + std::to_string(n);
}

/// Reads the id of a record of a section with `count` records and checks that it is new.
template <typename Slot>
std::size_t read_record_id(TokenStream& s, const std::string& kind, std::vector<Slot>& slots) {
  const long long id = s.next_integer("a " + kind + " id");
  if (id < 1 || static_cast<std::size_t>(id) > slots.size()) {
    s.fail(s.last(), "expected a " + kind + " id " + range_text(slots.size()));
  }
  const std::size_t index = static_cast<std::size_t>(id - 1);
  if (slots[index])
    s.fail(s.last(), "expected a new " + kind + " id: " + kind + " " + std::to_string(id) +
                         " is given twice");
  return index;
}

IdRef read_ref(TokenStream& s, const std::string& what) {
  IdRef r;
  r.id = s.next_integer(what);
  r.token = s.last();
  return r;
}

void parse_cell(TokenStream& s, RawTess& raw) {
  raw.has_cells = true;
  raw.cell_count = s.next_count("the number of cells");
  raw.cell_count_token = s.last();
  while (!s.done() && is_subsection(s.peek().text)) {
    const Token sub = s.next("a sub-section");
    if (sub.text == "*id") {
      for (std::size_t i = 0; i < raw.cell_count; ++i) s.next_integer("a cell identifier");
    } else if (sub.text == "*seed") {
      raw.seed_token = sub;
      s.check_room(raw.cell_count, raw.cell_count_token, "the number of cells");
      raw.seeds.assign(raw.cell_count, std::nullopt);
      for (std::size_t i = 0; i < raw.cell_count; ++i) {
        const std::size_t index = read_record_id(s, "seed", raw.seeds);
        RawSeed seed;
        for (int k = 0; k < 3; ++k) seed.position[k] = s.next_real("a seed coordinate");
        seed.weight = s.next_real("a seed weight");
        raw.seeds[index] = seed;
      }
    } else {
      // *ori, *crysym, *orispread, *lam, *mode, ...: not used here.
      s.skip_until(is_keyword);
    }
  }
}

void parse_vertex(TokenStream& s, RawTess& raw) {
  raw.vertices.assign(s.next_record_count("the number of vertices"), std::nullopt);
  for (std::size_t i = 0; i < raw.vertices.size(); ++i) {
    const std::size_t index = read_record_id(s, "vertex", raw.vertices);
    Eigen::Vector3d x;
    for (int k = 0; k < 3; ++k) x[k] = s.next_real("a vertex coordinate");
    s.next_integer("a vertex state");
    raw.vertices[index] = x;
  }
}

void parse_edge(TokenStream& s, RawTess& raw) {
  raw.has_edges = true;
  raw.edges.assign(s.next_record_count("the number of edges"), std::nullopt);
  for (std::size_t i = 0; i < raw.edges.size(); ++i) {
    const std::size_t index = read_record_id(s, "edge", raw.edges);
    IdRef a = read_ref(s, "the first vertex id of an edge");
    IdRef b = read_ref(s, "the second vertex id of an edge");
    s.next_integer("an edge state");
    raw.edges[index] = std::make_pair(std::move(a), std::move(b));
  }
}

void parse_face(TokenStream& s, RawTess& raw) {
  raw.faces.assign(s.next_record_count("the number of faces"), std::nullopt);
  for (std::size_t i = 0; i < raw.faces.size(); ++i) {
    const std::size_t index = read_record_id(s, "face", raw.faces);
    RawFace face;
    face.id_token = s.last();
    const std::string fid = face.id_token.text;
    const std::size_t nv = s.next_record_count("the number of vertices of face " + fid);
    if (nv < 3) s.fail(s.last(), "expected at least 3 vertices in face " + fid);
    for (std::size_t k = 0; k < nv; ++k) {
      face.vertices.push_back(read_ref(s, "a vertex id of face " + fid));
    }
    const std::size_t ne = s.next_record_count("the number of edges of face " + fid);
    for (std::size_t k = 0; k < ne; ++k)
      face.edges.push_back(read_ref(s, "an edge id of face " + fid));
    for (int k = 0; k < 4; ++k) s.next_real("a coefficient of the equation of face " + fid);
    s.next_integer("the state of face " + fid);
    s.next_integer("the interpolation point of face " + fid);
    for (int k = 0; k < 3; ++k)
      s.next_real("a coordinate of the interpolation point of face " + fid);
    raw.faces[index] = std::move(face);
  }
}

void parse_polyhedron(TokenStream& s, RawTess& raw) {
  raw.polyhedra.assign(s.next_record_count("the number of polyhedra"), std::nullopt);
  for (std::size_t i = 0; i < raw.polyhedra.size(); ++i) {
    const std::size_t index = read_record_id(s, "polyhedron", raw.polyhedra);
    RawPolyhedron p;
    p.id_token = s.last();
    const std::string pid = p.id_token.text;
    const std::size_t nf = s.next_record_count("the number of faces of polyhedron " + pid);
    if (nf < 4) s.fail(s.last(), "expected at least 4 faces in polyhedron " + pid);
    for (std::size_t k = 0; k < nf; ++k) {
      p.faces.push_back(read_ref(s, "a signed face id of polyhedron " + pid));
    }
    raw.polyhedra[index] = std::move(p);
  }
}

void parse_domain(TokenStream& s, RawTess& raw) {
  while (!s.done() && is_subsection(s.peek().text)) {
    const Token sub = s.next("a sub-section");
    if (sub.text == "*general") {
      raw.domain_type = s.next("the domain type").text;
    }
    // *vertex, *edge, *face: the domain topology is rebuilt from the boundary faces instead.
    s.skip_until(is_keyword);
  }
}

RawTess parse(TokenStream& s) {
  RawTess raw;
  const Token& first = s.next("***tess");
  if (first.text != "***tess") s.fail(first, "expected ***tess at the start of a Neper .tess file");
  while (true) {
    s.set_section("");
    if (s.done()) s.fail_at_end("file ends before ***end (expected a section such as **face)");
    const Token tok = s.next("a section");
    if (tok.text == "***end") {
      raw.end_token = tok;
      break;
    }
    if (!is_section(tok.text)) {
      s.fail(tok, "expected a section name (such as **vertex) or ***end");
    }
    if (!raw.seen.insert(tok.text).second) {
      s.fail(tok, "expected each section once: " + tok.text + " appears twice");
    }
    s.set_section(tok.text);
    if (tok.text == "**format") {
      const Token& f = s.next("the format version");
      if (f.text.rfind("2.", 0) != 0 && f.text.rfind("3.", 0) != 0) {
        s.fail(f, "expected format 2.x or 3.x");
      }
    } else if (tok.text == "**general") {
      const long long dim = s.next_integer("the dimension");
      if (dim != 3) s.fail(s.last(), "expected dimension 3 (a 3D tessellation)");
      if (!s.done() && !is_keyword(s.peek().text)) s.next("the tessellation type");
    } else if (tok.text == "**cell") {
      parse_cell(s, raw);
    } else if (tok.text == "**vertex") {
      parse_vertex(s, raw);
    } else if (tok.text == "**edge") {
      parse_edge(s, raw);
    } else if (tok.text == "**face") {
      parse_face(s, raw);
    } else if (tok.text == "**polyhedron") {
      parse_polyhedron(s, raw);
    } else if (tok.text == "**domain") {
      parse_domain(s, raw);
    } else {
      // **periodic, **scale, ...: not used here.
      s.skip_until(is_section);
    }
    if (!s.done() && !is_section(s.peek().text)) {
      s.fail(s.peek(), "expected the end of " + tok.text + " (a section name or ***end)");
    }
  }
  for (const char* required : {"**vertex", "**face", "**polyhedron"}) {
    if (!raw.seen.count(required)) {
      s.fail(raw.end_token, std::string("expected a ") + required + " section before ***end");
    }
  }
  return raw;
}

/// Checks every id reference against the counts of the referenced sections.
void check_references(const TokenStream& s, const RawTess& raw) {
  const std::size_t nv = raw.vertices.size();
  const std::size_t ne = raw.edges.size();
  const std::size_t nf = raw.faces.size();
  auto check_vertex = [&](const IdRef& r) {
    if (r.id < 1 || static_cast<std::size_t>(r.id) > nv) {
      s.fail(r.token, "expected a vertex id " + range_text(nv));
    }
  };
  for (const auto& e : raw.edges) {
    check_vertex(e->first);
    check_vertex(e->second);
  }
  for (const auto& f : raw.faces) {
    for (const IdRef& r : f->vertices) check_vertex(r);
    for (std::size_t k = 0; k < f->vertices.size(); ++k) {
      for (std::size_t j = 0; j < k; ++j) {
        if (f->vertices[j].id == f->vertices[k].id) {
          s.fail(f->vertices[k].token, "expected distinct vertex ids in face " + f->id_token.text);
        }
      }
    }
    if (raw.has_edges) {
      for (const IdRef& r : f->edges) {
        if (r.id == 0 || static_cast<std::size_t>(std::llabs(r.id)) > ne) {
          s.fail(r.token, "expected a signed edge id with magnitude " + range_text(ne));
        }
      }
    }
  }
  for (const auto& p : raw.polyhedra) {
    for (const IdRef& r : p->faces) {
      if (r.id == 0 || static_cast<std::size_t>(std::llabs(r.id)) > nf) {
        s.fail(r.token, "expected a signed face id with magnitude " + range_text(nf));
      }
    }
  }
  if (raw.has_cells && raw.cell_count != raw.polyhedra.size()) {
    s.fail(raw.cell_count_token,
           "expected " + std::to_string(raw.polyhedra.size()) + " cells (one per polyhedron)");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reader

ImportedCells read_neper_tess(const std::string& path, double length_scale) {
  if (!(length_scale > 0.0) || !std::isfinite(length_scale)) {
    Diagnostic d;
    d.file = path;
    d.key = "grains.tess_unit";
    std::ostringstream v;
    v << length_scale;
    d.value = v.str();
    d.unit = "m (length)";
    d.range = "> 0";
    d.message = "expected a positive length scale for the .tess coordinates";
    throw InputError(std::move(d));
  }
  TokenStream s = tokenise(path);
  const RawTess raw = parse(s);
  check_references(s, raw);

  ImportedCells cells;
  cells.origin.file = path;
  cells.vertices.reserve(raw.vertices.size());
  for (const auto& v : raw.vertices) cells.vertices.push_back(*v * length_scale);

  cells.face_offsets.assign(1, 0);
  cells.origin.face_lines.reserve(raw.faces.size());
  for (const auto& f : raw.faces) {
    for (const IdRef& r : f->vertices)
      cells.face_vertices.push_back(static_cast<std::uint32_t>(r.id - 1));
    cells.face_offsets.push_back(static_cast<std::uint32_t>(cells.face_vertices.size()));
    cells.origin.face_lines.push_back(f->id_token.line);
  }

  cells.polyhedron_offsets.assign(1, 0);
  cells.origin.polyhedron_lines.reserve(raw.polyhedra.size());
  for (const auto& p : raw.polyhedra) {
    for (const IdRef& r : p->faces) {
      cells.polyhedron_faces.push_back(
          SignedFace{static_cast<std::uint32_t>(std::llabs(r.id) - 1), r.id > 0});
      cells.origin.polyhedron_face_lines.push_back(r.token.line);
    }
    cells.polyhedron_offsets.push_back(static_cast<std::uint32_t>(cells.polyhedron_faces.size()));
    cells.origin.polyhedron_lines.push_back(p->id_token.line);
  }

  cells.seeds.reserve(raw.seeds.size());
  cells.weights.reserve(raw.seeds.size());
  for (const auto& seed : raw.seeds) {
    cells.seeds.push_back(seed->position * length_scale);
    cells.weights.push_back(seed->weight * length_scale);
  }
  cells.domain_type = raw.domain_type;
  return cells;
}

// ---------------------------------------------------------------------------------------------
// Writer

namespace {

/// A group of boundary faces on one plane: one Neper domain face.
struct DomainFace {
  Eigen::Vector3d normal;  ///< outward
  double offset = 0.0;
  Boundary tag = Boundary::lateral;
  std::vector<std::uint32_t> faces;
  std::set<std::uint32_t> vertices;
  std::string label;
  std::vector<std::uint32_t> loop_vertices;  ///< domain vertex ids (0-based), inward normal
  std::vector<std::uint32_t> loop_edges;     ///< domain edge ids (0-based)
};

struct DomainEdge {
  std::uint32_t a = 0;  ///< domain vertex ids (0-based)
  std::uint32_t b = 0;
  std::string label;
  std::vector<std::uint32_t> tess_edges;  ///< 0-based
};

struct DomainVertex {
  std::uint32_t tess_vertex = 0;
  std::string label;
};

struct Domain {
  std::vector<DomainFace> faces;
  std::vector<DomainEdge> edges;
  std::vector<DomainVertex> vertices;
  bool complete = false;  ///< false: only *general can be written
};

const char* box_label(Boundary b) {
  switch (b) {
    case Boundary::x_min:
      return "x0";
    case Boundary::x_max:
      return "x1";
    case Boundary::y_min:
      return "y0";
    case Boundary::y_max:
      return "y1";
    case Boundary::bottom:
      return "z0";
    case Boundary::top:
      return "z1";
    default:
      return "";
  }
}

/// Rebuilds the Neper domain (faces, edges, vertices) from the boundary faces of `t`.
Domain build_domain(const Tessellation& t,
                    const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges) {
  Domain d;
  const geometry::BoundingBox box = geometry::bounding_box(t.vertices);
  const double tol =
      1e-9 * std::max((box.hi - box.lo).maxCoeff(), std::numeric_limits<double>::min());
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    if (t.shared(f)) continue;
    Eigen::Vector3d n = loop_normal(t.vertices, t.face(f));
    if (n.norm() == 0.0) return d;
    n.normalize();
    const double offset = n.dot(loop_centre(t.vertices, t.face(f)));
    DomainFace* target = nullptr;
    for (DomainFace& df : d.faces) {
      if ((df.normal - n).norm() < 1e-6 && std::abs(df.offset - offset) < 1e3 * tol &&
          df.tag == t.face_boundary[f]) {
        target = &df;
      }
    }
    if (!target) {
      d.faces.push_back({n, offset, t.face_boundary[f], {}, {}, "", {}, {}});
      target = &d.faces.back();
    }
    target->faces.push_back(static_cast<std::uint32_t>(f));
    for (std::uint32_t v : t.face(f)) target->vertices.insert(v);
  }
  // Labels: x0 ... z1 for the box sides and top/bottom, f1, f2, ... otherwise.
  std::set<std::string> used;
  int next_facet = 1;
  for (DomainFace& df : d.faces) {
    std::string label = box_label(df.tag);
    if (label.empty() || used.count(label)) label = "f" + std::to_string(next_facet++);
    used.insert(label);
    df.label = label;
  }
  // Domain faces of every tessellation vertex (ascending).
  std::vector<std::vector<std::uint32_t>> vertex_faces(t.vertices.size());
  for (std::uint32_t i = 0; i < d.faces.size(); ++i) {
    for (std::uint32_t v : d.faces[i].vertices) vertex_faces[v].push_back(i);
  }
  // Domain vertices: tessellation vertices on three or more domain faces.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> pair_vertices;
  for (std::uint32_t v = 0; v < t.vertices.size(); ++v) {
    const auto& on = vertex_faces[v];
    if (on.size() < 3) continue;
    std::vector<std::string> labels;
    for (std::uint32_t i : on) labels.push_back(d.faces[i].label);
    std::sort(labels.begin(), labels.end());
    std::string label;
    for (const auto& l : labels) label += l;
    const auto id = static_cast<std::uint32_t>(d.vertices.size());
    d.vertices.push_back({v, label});
    for (std::size_t i = 0; i < on.size(); ++i) {
      for (std::size_t j = i + 1; j < on.size(); ++j) pair_vertices[{on[i], on[j]}].push_back(id);
    }
  }
  // Domain edges: the tessellation edges shared by two domain faces, between two domain vertices.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> pair_edges;
  for (std::uint32_t e = 0; e < edges.size(); ++e) {
    std::vector<std::uint32_t> both;
    std::set_intersection(vertex_faces[edges[e].first].begin(), vertex_faces[edges[e].first].end(),
                          vertex_faces[edges[e].second].begin(),
                          vertex_faces[edges[e].second].end(), std::back_inserter(both));
    for (std::size_t i = 0; i < both.size(); ++i) {
      for (std::size_t j = i + 1; j < both.size(); ++j) pair_edges[{both[i], both[j]}].push_back(e);
    }
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_of_pair;
  for (const auto& [pair, tess_edges] : pair_edges) {
    const auto it = pair_vertices.find(pair);
    if (it == pair_vertices.end() || it->second.size() != 2) return d;
    std::string la = d.faces[pair.first].label;
    std::string lb = d.faces[pair.second].label;
    if (lb < la) std::swap(la, lb);
    edge_of_pair[pair] = static_cast<std::uint32_t>(d.edges.size());
    d.edges.push_back({it->second[0], it->second[1], la + lb, tess_edges});
  }
  // Domain face loops: chain the domain edges of each face, then orient the normal inwards.
  for (std::size_t i = 0; i < d.faces.size(); ++i) {
    std::vector<std::uint32_t> face_edges;
    for (const auto& [pair, id] : edge_of_pair) {
      if (pair.first == i || pair.second == i) face_edges.push_back(id);
    }
    std::sort(face_edges.begin(), face_edges.end());
    if (face_edges.size() < 3) return d;
    std::vector<std::uint32_t> loop{d.edges[face_edges[0]].a, d.edges[face_edges[0]].b};
    std::vector<std::uint32_t> loop_edges{face_edges[0]};
    std::vector<bool> used_edge(face_edges.size(), false);
    used_edge[0] = true;
    while (loop_edges.size() < face_edges.size()) {
      bool found = false;
      for (std::size_t k = 0; k < face_edges.size() && !found; ++k) {
        if (used_edge[k]) continue;
        const DomainEdge& e = d.edges[face_edges[k]];
        if (e.a == loop.back() || e.b == loop.back()) {
          loop.push_back(e.a == loop.back() ? e.b : e.a);
          loop_edges.push_back(face_edges[k]);
          used_edge[k] = true;
          found = true;
        }
      }
      if (!found) return d;
    }
    if (loop.back() != loop.front()) return d;
    loop.pop_back();
    std::vector<Eigen::Vector3d> x;
    for (std::uint32_t v : loop) x.push_back(t.vertices[d.vertices[v].tess_vertex]);
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < x.size(); ++k) n += x[k].cross(x[(k + 1) % x.size()]);
    if (n.dot(d.faces[i].normal) > 0.0) {
      // Reverse the loop: vertex k and edge k (from vertex k to k + 1) map to the reversed order.
      std::reverse(loop.begin() + 1, loop.end());
      std::reverse(loop_edges.begin(), loop_edges.end());
    }
    d.faces[i].loop_vertices = loop;
    d.faces[i].loop_edges = loop_edges;
  }
  d.complete = !d.faces.empty();
  return d;
}

}  // namespace

void write_neper_tess(const Tessellation& t, const std::string& path, double length_scale) {
  if (!(length_scale > 0.0) || !std::isfinite(length_scale)) {
    throw std::runtime_error("cannot write " + path + ": the length scale must be positive");
  }
  // Values as written: lengths in file units, and no negative zeros.
  auto plain = [](double x) { return x == 0.0 ? 0.0 : x; };
  auto coordinate = [&](double x) { return plain(x / length_scale); };

  // Edges: distinct vertex pairs in order of first appearance in the face loops.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_id;
  std::vector<std::vector<long long>> face_edges(t.face_count());
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    const auto loop = t.face(f);
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const std::uint32_t a = loop[k];
      const std::uint32_t b = loop[(k + 1) % loop.size()];
      const auto key = std::minmax(a, b);
      auto it = edge_id.find(key);
      if (it == edge_id.end()) {
        it = edge_id.emplace(key, static_cast<std::uint32_t>(edges.size())).first;
        edges.emplace_back(a, b);
      }
      const long long id = static_cast<long long>(it->second) + 1;
      face_edges[f].push_back(edges[it->second].first == a ? id : -id);
    }
  }
  const Domain domain = build_domain(t, edges);

  std::ostringstream o;
  o.precision(std::numeric_limits<double>::max_digits10);
  o << "***tess\n **format\n   3.4\n **general\n   3 standard\n";
  const std::size_t ng = t.grain_count();
  o << " **cell\n  " << ng << '\n';
  if (t.seeds.size() == ng && ng > 0) {
    o << "  *seed\n";
    for (std::size_t g = 0; g < ng; ++g) {
      const double w = t.weights.size() == ng ? t.weights[g] : 0.0;
      o << "   " << g + 1 << ' ' << coordinate(t.seeds[g].x()) << ' ' << coordinate(t.seeds[g].y())
        << ' ' << coordinate(t.seeds[g].z()) << ' ' << coordinate(w) << '\n';
    }
  }
  o << " **vertex\n " << t.vertices.size() << '\n';
  for (std::size_t v = 0; v < t.vertices.size(); ++v) {
    o << "   " << v + 1 << ' ' << coordinate(t.vertices[v].x()) << ' '
      << coordinate(t.vertices[v].y()) << ' ' << coordinate(t.vertices[v].z()) << " 0\n";
  }
  o << " **edge\n " << edges.size() << '\n';
  for (std::size_t e = 0; e < edges.size(); ++e) {
    o << "   " << e + 1 << ' ' << edges[e].first + 1 << ' ' << edges[e].second + 1 << " 0\n";
  }
  o << " **face\n " << t.face_count() << '\n';
  for (std::size_t f = 0; f < t.face_count(); ++f) {
    const auto loop = t.face(f);
    o << "   " << f + 1 << ' ' << loop.size();
    for (std::uint32_t v : loop) o << ' ' << v + 1;
    o << "\n     " << face_edges[f].size();
    for (long long e : face_edges[f]) o << ' ' << e;
    Eigen::Vector3d n = loop_normal(t.vertices, loop);
    if (n.norm() > 0.0) n.normalize();
    const double d = n.dot(loop_centre(t.vertices, loop));
    o << "\n    " << coordinate(d) << ' ' << plain(n.x()) << ' ' << plain(n.y()) << ' '
      << plain(n.z()) << "\n     0 0 0 0 0\n";
  }
  o << " **polyhedron\n " << ng << '\n';
  for (std::size_t g = 0; g < ng; ++g) {
    const auto faces = t.grain(g);
    o << "   " << g + 1 << ' ' << faces.size();
    for (std::uint32_t f : faces) {
      o << ' ' << (t.outward(f, g) ? "" : "-") << f + 1;
    }
    o << '\n';
  }
  o << " **domain\n  *general\n   "
    << (t.domain.kind == DomainKind::box        ? "cube"
        : t.domain.kind == DomainKind::cylinder ? "cylinder"
                                                : "poly")
    << '\n';
  if (domain.complete) {
    o << "  *vertex\n   " << domain.vertices.size() << '\n';
    for (std::size_t v = 0; v < domain.vertices.size(); ++v) {
      const Eigen::Vector3d& x = t.vertices[domain.vertices[v].tess_vertex];
      o << "   " << v + 1 << ' ' << coordinate(x.x()) << ' ' << coordinate(x.y()) << ' '
        << coordinate(x.z()) << ' ' << domain.vertices[v].label << "\n      1 "
        << domain.vertices[v].tess_vertex + 1 << '\n';
    }
    o << "  *edge\n   " << domain.edges.size() << '\n';
    for (std::size_t e = 0; e < domain.edges.size(); ++e) {
      const DomainEdge& de = domain.edges[e];
      o << "   " << e + 1 << " 2 " << de.a + 1 << ' ' << de.b + 1 << "\n     " << de.label
        << "\n     " << de.tess_edges.size();
      for (std::uint32_t te : de.tess_edges) o << ' ' << te + 1;
      o << '\n';
    }
    o << "  *face\n   " << domain.faces.size() << '\n';
    for (std::size_t i = 0; i < domain.faces.size(); ++i) {
      const DomainFace& df = domain.faces[i];
      o << "   " << i + 1 << ' ' << df.loop_vertices.size();
      for (std::uint32_t v : df.loop_vertices) o << ' ' << v + 1;
      o << "\n     " << df.loop_edges.size();
      for (std::uint32_t e : df.loop_edges) o << ' ' << e + 1;
      // Neper writes domain planes with the normal pointing into the domain.
      o << "\n     plane\n     4 " << coordinate(-df.offset) << ' ' << plain(-df.normal.x()) << ' '
        << plain(-df.normal.y()) << ' ' << plain(-df.normal.z()) << "\n     " << df.label
        << "\n     " << df.faces.size();
      for (std::uint32_t f : df.faces) o << ' ' << f + 1;
      o << '\n';
    }
  }
  o << "***end\n";

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write Neper file " + path + ": cannot open it");
  out << o.str();
  out.close();
  if (!out) throw std::runtime_error("cannot write Neper file " + path + ": write failed");
}

}  // namespace gbm::io
