// mesh3: mesh the volume bounded by a closed triangulated .off surface with
// CGAL Mesh_3 and write the resulting C3T3 as a Medit .mesh file.
//
// Part of the tetbound CGAL pipeline (pipelines/cgal/). Written against
// CGAL 5.5 (header only); build with `make -C pipelines/cgal`.
//
// All length criteria are given *relative to the diagonal of the axis-aligned
// bounding box of the input surface* and are multiplied by that diagonal
// before being handed to CGAL. A value of 0 disables a criterion, as in CGAL.
//
// Output is written by CGAL's own Medit writer
// (Mesh_complex_3_in_triangulation_3::output_to_medit -> CGAL::IO::output_to_medit)
// to a temporary file next to OUT, which is renamed onto OUT on success.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polyhedral_mesh_domain_3.h>
#include <CGAL/Polyhedral_mesh_domain_with_features_3.h>
#include <CGAL/make_mesh_3.h>

#include <CGAL/IO/OFF.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Random.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/version.h>
#include <CGAL/version_macros.h>

#include <cerrno>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h> // getpid

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Surface;

// Plain polyhedral domain (no sharp-feature protection).
typedef CGAL::Polyhedral_mesh_domain_3<Surface, K> Plain_domain;
typedef CGAL::Mesh_triangulation_3<Plain_domain>::type Plain_tr;
typedef CGAL::Mesh_complex_3_in_triangulation_3<Plain_tr> Plain_c3t3;

// Polyhedral domain with protected sharp edges / corners (--features).
typedef CGAL::Polyhedral_mesh_domain_with_features_3<K, Surface> Feature_domain;
typedef CGAL::Mesh_triangulation_3<Feature_domain>::type Feature_tr;
typedef CGAL::Mesh_complex_3_in_triangulation_3<
    Feature_tr, Feature_domain::Corner_index, Feature_domain::Curve_index>
    Feature_c3t3;

typedef std::chrono::steady_clock Clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Options {
  std::string in_path;
  std::string out_path;
  // Criteria; lengths relative to the bbox diagonal. 0 = criterion disabled.
  double facet_angle = 25.0;      // degrees (lower bound)
  double facet_size = 0.05;       // relative
  double facet_distance = 0.004;  // relative
  double cell_radius_edge_ratio = 3.0;
  double cell_size = 0.05;        // relative
  double edge_size = -1.0;        // relative; only with --features; <0 = auto
  double feature_angle = 60.0;    // degrees, only with --features
  // Optimisers (CGAL's make_mesh_3 defaults: perturb + exude, no ODT/Lloyd).
  bool odt = false;
  bool lloyd = false;
  bool perturb = true;
  bool exude = true;
  double time_limit = 0.0;  // seconds per optimiser; 0 = no limit
  unsigned int seed = 0;
  bool features = false;
  // Medit writer flags (CGAL's output_to_medit(os, rebind, show_patches)).
  bool rebind = true;
  bool show_patches = false;
};

void print_help(std::ostream& os) {
  os << "usage: mesh3 IN.off OUT.mesh [options]\n"
        "\n"
        "Mesh the volume bounded by the closed triangle surface IN.off with\n"
        "CGAL Mesh_3 (" CGAL_VERSION_STR ") and write the complex as Medit OUT.mesh\n"
        "(via CGAL's output_to_medit). OUT is written to a temporary file in\n"
        "the same directory and renamed into place on success.\n"
        "\n"
        "All SIZES/DISTANCES are RELATIVE to the diagonal L of the input's\n"
        "axis-aligned bounding box (e.g. --cell-size 0.05 means 0.05*L).\n"
        "A value of 0 disables that criterion (CGAL convention).\n"
        "\n"
        "Mesh criteria:\n"
        "  --facet-angle A             min surface facet angle, degrees   [25]\n"
        "  --facet-size S              max surface Delaunay ball radius   [0.05]\n"
        "  --facet-distance D          max facet-to-surface distance      [0.004]\n"
        "  --cell-radius-edge-ratio R  max circumradius/shortest edge     [3]\n"
        "  --cell-size C               max tet circumradius               [0.05]\n"
        "  --features                  protect sharp edges/corners\n"
        "                              (Polyhedral_mesh_domain_with_features_3)\n"
        "  --feature-angle DEG         dihedral angle for sharp edges     [60]\n"
        "  --edge-size E               max feature edge length (with --features)\n"
        "                              [default: facet-size, else cell-size, else 0.05]\n"
        "\n"
        "Optimisation (defaults are CGAL make_mesh_3's: perturb+exude on):\n"
        "  --odt / --no-odt            ODT smoothing                      [off]\n"
        "  --lloyd / --no-lloyd        Lloyd smoothing                    [off]\n"
        "  --perturb / --no-perturb    sliver perturbation                [on]\n"
        "  --exude / --no-exude        sliver exudation                   [on]\n"
        "  --time-limit T              per-optimiser time limit, seconds;\n"
        "                              0 = none (default, reproducible). CGAL's own\n"
        "                              default limits perturb/exude to the\n"
        "                              refinement time, which is not reproducible.\n"
        "\n"
        "Other:\n"
        "  --seed N                    seed for CGAL::get_default_random() and the\n"
        "                              domain's initial-point generator   [0]\n"
        "  --medit-patches             output_to_medit show_patches=true: write each\n"
        "                              boundary triangle once, labelled by surface\n"
        "                              patch (default: CGAL default, each boundary\n"
        "                              triangle twice, once per orientation,\n"
        "                              labelled by the adjacent subdomain)\n"
        "  --medit-no-rebind           output_to_medit rebind=false (raw subdomain\n"
        "                              indices instead of 1..n)\n"
        "  -h, --help                  this help\n"
        "\n"
        "Prints vertex/facet/cell counts and timings to stderr.\n"
        "Exit status: 0 ok, 1 input/meshing/output error, 2 usage error.\n";
}

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "mesh3: " << msg << "\n(try 'mesh3 --help')\n";
  std::exit(2);
}

[[noreturn]] void fail(const std::string& msg) {
  std::cerr << "mesh3: error: " << msg << "\n";
  std::exit(1);
}

double parse_double(const char* opt, const char* s) {
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || errno != 0 || !std::isfinite(v) || v < 0)
    usage_error(std::string("invalid value for ") + opt + ": '" + s +
                "' (need a finite number >= 0)");
  return v;
}

unsigned int parse_uint(const char* opt, const char* s) {
  char* end = nullptr;
  errno = 0;
  unsigned long v = std::strtoul(s, &end, 10);
  if (end == s || *end != '\0' || errno != 0 || s[0] == '-' || v > 0xffffffffUL)
    usage_error(std::string("invalid value for ") + opt + ": '" + s + "'");
  return static_cast<unsigned int>(v);
}

Options parse_args(int argc, char** argv) {
  Options o;
  int npos = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* opt) -> const char* {
      if (i + 1 >= argc) usage_error(std::string("missing value for ") + opt);
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      print_help(std::cout);
      std::exit(0);
    } else if (a == "--facet-angle") {
      o.facet_angle = parse_double("--facet-angle", value("--facet-angle"));
    } else if (a == "--facet-size") {
      o.facet_size = parse_double("--facet-size", value("--facet-size"));
    } else if (a == "--facet-distance") {
      o.facet_distance = parse_double("--facet-distance", value("--facet-distance"));
    } else if (a == "--cell-radius-edge-ratio") {
      o.cell_radius_edge_ratio =
          parse_double("--cell-radius-edge-ratio", value("--cell-radius-edge-ratio"));
    } else if (a == "--cell-size") {
      o.cell_size = parse_double("--cell-size", value("--cell-size"));
    } else if (a == "--edge-size") {
      o.edge_size = parse_double("--edge-size", value("--edge-size"));
    } else if (a == "--feature-angle") {
      o.feature_angle = parse_double("--feature-angle", value("--feature-angle"));
    } else if (a == "--time-limit") {
      o.time_limit = parse_double("--time-limit", value("--time-limit"));
    } else if (a == "--seed") {
      o.seed = parse_uint("--seed", value("--seed"));
    } else if (a == "--odt") {
      o.odt = true;
    } else if (a == "--no-odt") {
      o.odt = false;
    } else if (a == "--lloyd") {
      o.lloyd = true;
    } else if (a == "--no-lloyd") {
      o.lloyd = false;
    } else if (a == "--perturb") {
      o.perturb = true;
    } else if (a == "--no-perturb") {
      o.perturb = false;
    } else if (a == "--exude") {
      o.exude = true;
    } else if (a == "--no-exude") {
      o.exude = false;
    } else if (a == "--features") {
      o.features = true;
    } else if (a == "--medit-patches") {
      o.show_patches = true;
    } else if (a == "--medit-no-rebind") {
      o.rebind = false;
    } else if (a.size() > 1 && a[0] == '-') {
      usage_error("unknown option '" + a + "'");
    } else {
      if (npos == 0) o.in_path = a;
      else if (npos == 1) o.out_path = a;
      else usage_error("unexpected argument '" + a + "'");
      ++npos;
    }
  }
  if (npos != 2) usage_error("need exactly two arguments: IN.off OUT.mesh");
  if (o.facet_angle > 30.0)
    std::cerr << "mesh3: warning: --facet-angle " << o.facet_angle
              << " > 30 degrees; Mesh_3 termination is only guaranteed up to 30\n";
  if (o.cell_radius_edge_ratio != 0.0 && o.cell_radius_edge_ratio < 2.0)
    std::cerr << "mesh3: warning: --cell-radius-edge-ratio " << o.cell_radius_edge_ratio
              << " < 2; Mesh_3 termination is only guaranteed for ratio >= 2\n";
  return o;
}

Surface read_surface(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail("cannot open '" + path + "': " + std::strerror(errno));
  // Read as a polygon soup first so that we can tell "unparsable" apart from
  // "parsed, but not a valid (manifold, consistently oriented) surface".
  std::vector<K::Point_3> points;
  std::vector<std::vector<std::size_t> > polygons;
  if (!CGAL::IO::read_OFF(in, points, polygons) || points.empty() || polygons.empty())
    fail("cannot read '" + path + "' as OFF (unreadable, truncated, malformed or empty)");
  for (const auto& poly : polygons) {
    if (poly.size() != 3)
      fail("'" + path + "' is not a triangle mesh (has a face with " +
           std::to_string(poly.size()) + " vertices)");
    for (std::size_t v : poly)
      if (v >= points.size()) fail("'" + path + "' has a face with an out-of-range vertex index");
  }
  if (!CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(polygons))
    fail("'" + path + "' is not a valid surface: non-manifold, inconsistently oriented or"
         " degenerate faces");
  Surface sm;
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, sm);
  if (!CGAL::is_triangle_mesh(sm))
    fail("'" + path + "' is not a triangle mesh (has non-triangular faces)");
  if (!CGAL::is_closed(sm))
    fail("'" + path + "' is not closed (has boundary edges); Mesh_3 needs a"
         " closed surface bounding a volume");
  if (CGAL::Polygon_mesh_processing::does_self_intersect(sm))
    std::cerr << "mesh3: warning: '" << path
              << "' self-intersects; the inside/outside test may be wrong\n";
  return sm;
}

template <class C3T3>
void write_medit_atomic(const C3T3& c3t3, const Options& o) {
  std::ostringstream tmpname;
  tmpname << o.out_path << ".tmp." << ::getpid();
  const std::string tmp = tmpname.str();
  {
    std::ofstream os(tmp, std::ios::out | std::ios::trunc);
    if (!os) fail("cannot create '" + tmp + "': " + std::strerror(errno));
    // CGAL's writer (sets precision 17 itself).
    c3t3.output_to_medit(os, o.rebind, o.show_patches);
    os.flush();
    if (!os) {
      std::remove(tmp.c_str());
      fail("write error on '" + tmp + "'");
    }
    os.close();
    if (os.fail()) {
      std::remove(tmp.c_str());
      fail("close failed on '" + tmp + "'");
    }
  }
  if (std::rename(tmp.c_str(), o.out_path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    std::remove(tmp.c_str());
    fail("cannot rename '" + tmp + "' to '" + o.out_path + "': " + err);
  }
}

template <class Domain, class C3T3>
int run(Domain& domain, const Options& o, double diag, CGAL::Random& rng,
        Clock::time_point t_start) {
  typedef typename C3T3::Triangulation Tr;
  typedef CGAL::Mesh_criteria_3<Tr> Criteria;
  namespace P = CGAL::parameters;

  domain.set_random_generator(&rng);

  double edge_size = 0.0;  // absolute
  if (o.features) {
    double rel = o.edge_size;
    if (rel < 0) rel = o.facet_size > 0 ? o.facet_size : (o.cell_size > 0 ? o.cell_size : 0.05);
    if (rel == 0) usage_error("--edge-size must be > 0 with --features");
    edge_size = rel * diag;
  }

  Criteria criteria(P::edge_size = (o.features ? edge_size : DBL_MAX),
                    P::facet_angle = o.facet_angle,
                    P::facet_size = o.facet_size * diag,
                    P::facet_distance = o.facet_distance * diag,
                    P::cell_radius_edge_ratio = o.cell_radius_edge_ratio,
                    P::cell_size = o.cell_size * diag);

  // make_mesh_3 option objects are run-time values, so choose them here.
  // Explicit time limits (default 0 = unlimited) keep the output independent
  // of machine speed.
  CGAL::parameters::internal::Perturb_options perturb_opt =
      o.perturb ? P::perturb(P::time_limit = o.time_limit) : P::no_perturb();
  CGAL::parameters::internal::Exude_options exude_opt =
      o.exude ? P::exude(P::time_limit = o.time_limit) : P::no_exude();
  CGAL::parameters::internal::Odt_options odt_opt =
      o.odt ? P::odt(P::time_limit = o.time_limit) : P::no_odt();
  CGAL::parameters::internal::Lloyd_options lloyd_opt =
      o.lloyd ? P::lloyd(P::time_limit = o.time_limit) : P::no_lloyd();

  const Clock::time_point t_mesh = Clock::now();
  // P::features(domain) is true for the with-features domain, false otherwise.
  C3T3 c3t3 = CGAL::make_mesh_3<C3T3>(domain, criteria, P::features(domain), lloyd_opt,
                                      odt_opt, perturb_opt, exude_opt);
  const double mesh_s = seconds_since(t_mesh);

  const std::size_t nv = c3t3.triangulation().number_of_vertices();
  const std::size_t nf = c3t3.number_of_facets_in_complex();
  const std::size_t nc = c3t3.number_of_cells_in_complex();
  if (nc == 0) fail("Mesh_3 produced no cells (is the surface closed and the criteria sane?)");

  const Clock::time_point t_write = Clock::now();
  write_medit_atomic(c3t3, o);
  const double write_s = seconds_since(t_write);

  std::cerr << "mesh3: vertices " << nv << ", boundary facets " << nf << ", cells " << nc
            << "\n"
            << "mesh3: time mesh " << mesh_s << " s, write " << write_s << " s, total "
            << seconds_since(t_start) << " s\n"
            << "mesh3: wrote " << o.out_path << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Clock::time_point t_start = Clock::now();
  const Options o = parse_args(argc, argv);

  // Reproducibility: fix CGAL's default RNG and give the domain its own
  // seeded generator (used for the initial points on the surface).
  CGAL::get_default_random() = CGAL::Random(o.seed);
  CGAL::Random domain_rng(o.seed);

  const Surface sm = read_surface(o.in_path);
  const CGAL::Bbox_3 bb = CGAL::Polygon_mesh_processing::bbox(sm);
  const double dx = bb.xmax() - bb.xmin(), dy = bb.ymax() - bb.ymin(),
               dz = bb.zmax() - bb.zmin();
  const double diag = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!(diag > 0) || !std::isfinite(diag)) fail("degenerate bounding box in '" + o.in_path + "'");

  std::cerr << "mesh3: CGAL " << CGAL_VERSION_STR << ", input " << o.in_path << ": "
            << sm.number_of_vertices() << " vertices, " << sm.number_of_faces()
            << " triangles, bbox diagonal " << diag << "\n"
            << "mesh3: criteria (absolute): facet_angle " << o.facet_angle
            << ", facet_size " << o.facet_size * diag << ", facet_distance "
            << o.facet_distance * diag << ", cell_radius_edge_ratio "
            << o.cell_radius_edge_ratio << ", cell_size " << o.cell_size * diag << "\n"
            << "mesh3: optimisers:" << (o.lloyd ? " lloyd" : "") << (o.odt ? " odt" : "")
            << (o.perturb ? " perturb" : "") << (o.exude ? " exude" : "")
            << ((o.lloyd || o.odt || o.perturb || o.exude) ? "" : " none") << ", seed "
            << o.seed << (o.features ? ", features on" : "") << "\n";

  try {
    if (o.features) {
      Feature_domain domain(sm);
      domain.detect_features(o.feature_angle);
      return run<Feature_domain, Feature_c3t3>(domain, o, diag, domain_rng, t_start);
    } else {
      Plain_domain domain(sm);
      return run<Plain_domain, Plain_c3t3>(domain, o, diag, domain_rng, t_start);
    }
  } catch (const std::exception& e) {
    fail(std::string("CGAL failure: ") + e.what());
  }
}
