// OpenSubdiv side of bench/bench_vs_opensubdiv.py (never part of g1cc), the twin of g1cc's
// bench_vs_opensubdiv example. On an OBJ mesh, with OMP_NUM_THREADS threads for evaluation (Far's
// tables are built on one thread; the evaluation loop is the one Osd::OmpEvaluator runs: patch
// lookup and basis evaluation per point, in parallel over faces), `time` prints one JSON line
// with the medians of REPEATS runs of (1) build: TopologyRefiner + adaptive refinement at
// ISOLATION + PatchTable (double precision, Gregory end caps) + PatchMap + local points,
// (2) evaluation of P, Pu, Pv on a KxK grid per face, (3) re-evaluation after the vertices move
// (local-point update + evaluation); `tessellate` the same for (4) tessellation: KxK samples per
// face with exact unit normals (Pu x Pv) and two triangles per grid cell; `memory` builds once
// and prints the peak resident memory.
//
// `points FILE QUANTITY` evaluates the points of FILE (written by bench_vs_opensubdiv.py: a
// little-endian int64 count n, then n int32 face ids, n float64 u, n float64 v) into fresh
// output arrays, as a user of the public API would: QUANTITY "p" (P), "d1" (P, Pu, Pv), "d2"
// (and Puu, Puv, Pvv), "normals" (unit Pu x Pv), "curvatures" (Gauss, mean, principal
// curvatures and directions), or "update-d1" (local-point update after the vertices move, then
// "d1"); it prints the median time (after one untimed run). Everything but the build runs more
// often than REPEATS when short (`median_of_enough`).
//
//   osd_bench MESH.obj ISOLATION K REPEATS time|tessellate|memory
//   osd_bench MESH.obj ISOLATION K REPEATS points FILE QUANTITY
#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "../../tests/opensubdiv/read_obj.h"

using namespace OpenSubdiv;

struct Point {
    double p[3] = {0, 0, 0};
    void Clear(void * = nullptr) { p[0] = p[1] = p[2] = 0; }
    void AddWithWeight(Point const &s, double w) { for (int c = 0; c < 3; ++c) p[c] += w * s.p[c]; }
};

static double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

static long peak_bytes() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6) * 1024;
    return 0;
}

struct Built {
    std::unique_ptr<Far::TopologyRefiner> refiner;
    std::unique_ptr<Far::PatchTable> table;
    std::unique_ptr<Far::PatchMap> map;
    std::vector<Point> vertices;  // refined levels, then local points
};

static Built build(Far::TopologyDescriptor const &descriptor, std::vector<Point> const &base, int isolation) {
    Sdc::Options options;
    options.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
    using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    Built b;
    b.refiner.reset(Factory::Create(descriptor, Factory::Options(Sdc::SCHEME_CATMARK, options)));
    b.refiner->RefineAdaptive(Far::TopologyRefiner::AdaptiveOptions(isolation));
    Far::PatchTableFactory::Options patch_options(isolation);
    patch_options.SetEndCapType(Far::PatchTableFactory::Options::ENDCAP_GREGORY_BASIS);
    patch_options.SetPatchPrecision<double>();
    b.table.reset(Far::PatchTableFactory::Create(*b.refiner, patch_options));
    b.map.reset(new Far::PatchMap(*b.table));
    int refined = b.refiner->GetNumVerticesTotal();
    b.vertices.resize(refined + b.table->GetNumLocalPoints());
    std::copy(base.begin(), base.end(), b.vertices.begin());
    return b;
}

static void update(Built &b, std::vector<Point> const &base) {
    std::copy(base.begin(), base.end(), b.vertices.begin());
    Far::PrimvarRefinerReal<double> primvar(*b.refiner);
    Point *source = b.vertices.data();
    for (int level = 1; level <= b.refiner->GetMaxLevel(); ++level) {
        Point *destination = source + b.refiner->GetLevel(level - 1).GetNumVertices();
        primvar.Interpolate(level, source, destination);
        source = destination;
    }
    if (b.table->GetNumLocalPoints())
        b.table->GetLocalPointStencilTable<double>()->UpdateValues(b.vertices.data(), b.vertices.data() + b.refiner->GetNumVerticesTotal());
}

// Calls sample(face, a, c, P, Pu, Pv) for the KxK grid of every base face, in parallel over faces.
template <class Sample>
static void for_each_sample(Built const &b, int k, Sample sample) {
    Far::PtexIndices ptex(*b.refiner);
    int faces = b.refiner->GetLevel(0).GetNumFaces();
#pragma omp parallel for schedule(dynamic, 64)
    for (int f = 0; f < faces; ++f) {
        int face = ptex.GetFaceId(f);
        double wp[20], wu[20], wv[20];
        for (int a = 0; a < k; ++a)
            for (int c = 0; c < k; ++c) {
                double u = double(a) / (k - 1), v = double(c) / (k - 1);
                Far::PatchTable::PatchHandle const *handle = b.map->FindPatch(face, u, v);
                b.table->EvaluateBasis(*handle, u, v, wp, wu, wv);
                Far::ConstIndexArray cvs = b.table->GetPatchVertices(*handle);
                Point p, pu, pv;
                for (int i = 0; i < cvs.size(); ++i) {
                    Point const &q = b.vertices[cvs[i]];
                    p.AddWithWeight(q, wp[i]);
                    pu.AddWithWeight(q, wu[i]);
                    pv.AddWithWeight(q, wv[i]);
                }
                sample(f, a, c, p, pu, pv);
            }
    }
}

static double evaluate(Built const &b, int k) {
    int faces = b.refiner->GetLevel(0).GetNumFaces();
    std::vector<double> sums(faces, 0.0);
    for_each_sample(b, k, [&](int f, int, int, Point const &p, Point const &pu, Point const &pv) {
        sums[f] += p.p[0] + pu.p[1] + pv.p[2];
    });
    double checksum = 0;
    for (double s : sums) checksum += s;
    return checksum;
}

struct Tessellation {
    std::vector<double> positions, normals;
    std::vector<int> triangles;
};

static Tessellation tessellate(Built const &b, int k) {
    size_t faces = b.refiner->GetLevel(0).GetNumFaces();
    Tessellation t;
    t.positions.resize(faces * k * k * 3);
    t.normals.resize(faces * k * k * 3);
    t.triangles.resize(faces * (k - 1) * (k - 1) * 6);
    for_each_sample(b, k, [&](int f, int a, int c, Point const &p, Point const &pu, Point const &pv) {
        size_t s = (size_t(f) * k + a) * k + c;
        double n[3] = {pu.p[1] * pv.p[2] - pu.p[2] * pv.p[1], pu.p[2] * pv.p[0] - pu.p[0] * pv.p[2],
                       pu.p[0] * pv.p[1] - pu.p[1] * pv.p[0]};
        double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int i = 0; i < 3; ++i) {
            t.positions[3 * s + i] = p.p[i];
            t.normals[3 * s + i] = length > 0 ? n[i] / length : 0;
        }
        if (a + 1 < k && c + 1 < k) {
            int base = f * k * k, *tri = &t.triangles[(size_t(f) * (k - 1) * (k - 1) + a * (k - 1) + c) * 6];
            int s00 = base + a * k + c, s10 = s00 + k, s11 = s10 + 1, s01 = s00 + 1;
            tri[0] = s00, tri[1] = s10, tri[2] = s11, tri[3] = s00, tri[4] = s11, tri[5] = s01;
        }
    });
    return t;
}

struct Query {
    std::vector<int> faces;
    std::vector<double> u, v;
};

static bool read_query(char const *path, Query &q) {
    std::FILE *file = std::fopen(path, "rb");
    if (!file) return false;
    long long n = 0;
    bool ok = std::fread(&n, sizeof n, 1, file) == 1 && n >= 0;
    if (ok) {
        q.faces.resize(n), q.u.resize(n), q.v.resize(n);
        ok = std::fread(q.faces.data(), sizeof(int), n, file) == size_t(n) &&
             std::fread(q.u.data(), sizeof(double), n, file) == size_t(n) &&
             std::fread(q.v.data(), sizeof(double), n, file) == size_t(n);
    }
    std::fclose(file);
    return ok;
}

static void cross(double const *a, double const *b, double *out) {
    out[0] = a[1] * b[2] - a[2] * b[1], out[1] = a[2] * b[0] - a[0] * b[2], out[2] = a[0] * b[1] - a[1] * b[0];
}
static double dot(double const *a, double const *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Evaluates the query into fresh arrays (`order` derivatives; normals or curvatures derived
// from them), in parallel over points; returns a checksum.
static double evaluate_query(Built const &b, Query const &q, std::string const &quantity) {
    size_t n = q.faces.size();
    int order = quantity == "p" ? 0 : (quantity == "d2" || quantity == "curvatures") ? 2 : 1;
    bool normals = quantity == "normals", curvatures = quantity == "curvatures";
    int arrays = curvatures ? 0 : normals ? 1 : order == 0 ? 1 : order == 1 ? 3 : 6;
    std::vector<std::vector<double>> out(arrays, std::vector<double>(3 * n));
    std::vector<double> scalars(curvatures ? 4 * n : 0), directions(curvatures ? 6 * n : 0);
    Far::PtexIndices ptex(*b.refiner);
#pragma omp parallel for schedule(static, 2048)
    for (long long k = 0; k < (long long)n; ++k) {
        double w[6][20];
        Far::PatchTable::PatchHandle const *handle = b.map->FindPatch(ptex.GetFaceId(q.faces[k]), q.u[k], q.v[k]);
        if (order == 0) b.table->EvaluateBasis(*handle, q.u[k], q.v[k], w[0]);
        else if (order == 1) b.table->EvaluateBasis(*handle, q.u[k], q.v[k], w[0], w[1], w[2]);
        else b.table->EvaluateBasis(*handle, q.u[k], q.v[k], w[0], w[1], w[2], w[3], w[4], w[5]);
        Far::ConstIndexArray cvs = b.table->GetPatchVertices(*handle);
        int fields = order == 0 ? 1 : order == 1 ? 3 : 6;
        Point d[6];
        for (int i = 0; i < cvs.size(); ++i) {
            Point const &p = b.vertices[cvs[i]];
            for (int f = 0; f < fields; ++f) d[f].AddWithWeight(p, w[f][i]);
        }
        if (normals) {
            double nn[3];
            cross(d[1].p, d[2].p, nn);
            double length = std::sqrt(dot(nn, nn));
            for (int c = 0; c < 3; ++c) out[0][3 * k + c] = length > 0 ? nn[c] / length : 0;
        } else if (curvatures) {
            double nn[3];
            cross(d[1].p, d[2].p, nn);
            double length = std::sqrt(dot(nn, nn));
            for (int c = 0; c < 3; ++c) nn[c] = length > 0 ? nn[c] / length : 0;
            double e = dot(d[1].p, d[1].p), f = dot(d[1].p, d[2].p), g = dot(d[2].p, d[2].p);
            double l = dot(d[3].p, nn), m = dot(d[4].p, nn), nv = dot(d[5].p, nn), det = e * g - f * f;
            double gauss = det > 0 ? (l * nv - m * m) / det : 0, mean = det > 0 ? (e * nv - 2 * f * m + g * l) / (2 * det) : 0;
            double root = std::sqrt(std::max(mean * mean - gauss, 0.0)), k1 = mean + root, k2 = mean - root;
            double du = m - k1 * f, dv = -(l - k1 * e), t[3];
            for (int c = 0; c < 3; ++c) t[c] = du * d[1].p[c] + dv * d[2].p[c];
            double tl = std::sqrt(dot(t, t));
            double d2[3];
            cross(nn, t, d2);
            double *s = &scalars[4 * k];
            s[0] = gauss, s[1] = mean, s[2] = k1, s[3] = k2;
            for (int c = 0; c < 3; ++c) directions[6 * k + c] = tl > 0 ? t[c] / tl : 0, directions[6 * k + 3 + c] = tl > 0 ? d2[c] / tl : 0;
        } else {
            for (int f = 0; f < fields; ++f)
                for (int c = 0; c < 3; ++c) out[f][3 * k + c] = d[f].p[c];
        }
    }
    double checksum = 0;
    for (auto const &o : out) checksum += o[0] + o[3 * n - 1];
    if (curvatures) checksum += scalars[0] + directions[0];
    return checksum;
}

int main(int argc, char **argv) {
    bool points_mode = argc == 8 && std::string(argv[5]) == "points";
    if (argc != 6 && !points_mode) {
        std::fprintf(stderr, "usage: osd_bench MESH.obj ISOLATION K REPEATS time|tessellate|memory\n"
                             "       osd_bench MESH.obj ISOLATION K REPEATS points FILE QUANTITY\n");
        return 2;
    }
    int isolation = std::atoi(argv[2]), k = std::atoi(argv[3]), repeats = std::atoi(argv[4]);
    std::string mode = argv[5];
    std::vector<Point> base;
    std::vector<int> sizes, indices;
    if (!read_obj(argv[1], base, sizes, indices)) { std::fprintf(stderr, "osd_bench: cannot read %s\n", argv[1]); return 1; }
    Far::TopologyDescriptor descriptor;
    descriptor.numVertices = (int)base.size();
    descriptor.numFaces = (int)sizes.size();
    descriptor.numVertsPerFace = sizes.data();
    descriptor.vertIndicesPerFace = indices.data();
    if (mode == "memory") {
        Built b = build(descriptor, base, isolation);
        update(b, base);
        std::printf("{\"patches\": %d, \"peak_bytes\": %ld}\n", b.table->GetNumPatchesTotal(), peak_bytes());
        return 0;
    }
    auto median = [&](auto step) {
        std::vector<double> times;
        for (int r = 0; r < std::max(1, repeats); ++r) { double t = now(); step(); times.push_back(now() - t); }
        std::sort(times.begin(), times.end());
        return times[times.size() / 2];
    };
    // At least REPEATS runs, and more, up to 5000, until the timed runs add up to 0.2 s: the rule
    // of bench_support::median_of_enough on the g1cc side (sub-millisecond calls timed three
    // times on a shared machine move by 2x between runs). Builds keep `median`, as there.
    auto median_of_enough = [&](auto step) {
        std::vector<double> times;
        double total = 0;
        while ((int)times.size() < std::max(1, repeats) || (total < 0.2 && times.size() < 5000)) {
            double t = now();
            step();
            times.push_back(now() - t);
            total += times.back();
        }
        std::sort(times.begin(), times.end());
        return times[times.size() / 2];
    };
    Built b;
    if (points_mode) {
        Query q;
        if (!read_query(argv[6], q)) { std::fprintf(stderr, "osd_bench: cannot read %s\n", argv[6]); return 1; }
        std::string quantity = argv[7];
        bool update_first = quantity.rfind("update-", 0) == 0;
        if (update_first) quantity = quantity.substr(7);
        b = build(descriptor, base, isolation);
        update(b, base);
        std::vector<Point> moved = base;
        for (auto &p : moved) p.p[0] *= 1.01;
        double checksum = evaluate_query(b, q, quantity);  // untimed, as the g1cc side does
        double seconds = median_of_enough([&] {
            if (update_first) update(b, moved);
            checksum += evaluate_query(b, q, quantity);
        });
        std::printf("{\"points\": %zu, \"seconds\": %.6f, \"checksum\": %.6g}\n", q.faces.size(), seconds, checksum);
        return 0;
    }
    if (mode == "tessellate") {
        b = build(descriptor, base, isolation);
        update(b, base);
        double checksum = 0;
        double tessellation_s = median_of_enough([&] { Tessellation t = tessellate(b, k); checksum += t.normals[0]; });
        std::printf("{\"faces\": %zu, \"k\": %d, \"tessellation_s\": %.6f, \"checksum\": %.6g}\n", sizes.size(), k,
                    tessellation_s, checksum);
        return 0;
    }
    double build_s = median([&] { b = build(descriptor, base, isolation); update(b, base); });
    double checksum = 0;
    double evaluation_s = median_of_enough([&] { checksum = evaluate(b, k); });
    std::vector<Point> moved = base;
    for (auto &q : moved) q.p[0] *= 1.01;
    double reevaluation_s = median_of_enough([&] { update(b, moved); checksum += evaluate(b, k); });
    std::printf("{\"faces\": %zu, \"isolation\": %d, \"k\": %d, \"build_s\": %.6f, \"evaluation_s\": %.6f, "
                "\"reevaluation_s\": %.6f, \"patches\": %d, \"checksum\": %.6g}\n",
                sizes.size(), isolation, k, build_s, evaluation_s, reevaluation_s,
                b.table->GetNumPatchesTotal(), checksum);
    return 0;
}
