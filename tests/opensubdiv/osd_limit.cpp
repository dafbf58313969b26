// Independent Catmull-Clark limit evaluation with OpenSubdiv (Far), for g1cc's tests only (it is
// not part of g1cc). Reads an OBJ (v and f lines, and the crease, corner, hole and
// interpolateboundary tags unless IGNORE_TAGS is given), refines it uniformly LEVELS times (boundary
// rule VTX_BOUNDARY_EDGE_ONLY unless the file asks for edges and corners; uniform creasing), and
// prints one line per vertex of the finest level: its refined position, its limit position and its
// unit limit normal (tangent1 x tangent2).
//
//   osd_limit MESH.obj LEVELS [ignore-tags]
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "read_obj.h"

using namespace OpenSubdiv;

struct Point {
    double p[3] = {0, 0, 0};
    void Clear(void * = nullptr) { p[0] = p[1] = p[2] = 0; }
    void AddWithWeight(Point const &src, double w) {
        for (int c = 0; c < 3; ++c) p[c] += w * src.p[c];
    }
};

int main(int argc, char **argv) {
    if (argc != 3 && !(argc == 4 && std::string(argv[3]) == "ignore-tags")) {
        std::fprintf(stderr, "usage: osd_limit MESH.obj LEVELS [ignore-tags]\n");
        return 2;
    }
    int levels = std::atoi(argv[2]);
    std::vector<Point> vertices;
    std::vector<int> sizes, indices;
    ObjTags tags;
    if (!read_obj(argv[1], vertices, sizes, indices, argc == 4 ? nullptr : &tags)) {
        std::fprintf(stderr, "osd_limit: cannot read %s\n", argv[1]);
        return 1;
    }
    Far::TopologyDescriptor descriptor;
    descriptor.numVertices = (int)vertices.size();
    descriptor.numFaces = (int)sizes.size();
    descriptor.numVertsPerFace = sizes.data();
    descriptor.vertIndicesPerFace = indices.data();
    descriptor.numCreases = (int)tags.crease_sharpness.size();
    descriptor.creaseVertexIndexPairs = tags.crease_pairs.data();
    descriptor.creaseWeights = tags.crease_sharpness.data();
    descriptor.numCorners = (int)tags.corners.size();
    descriptor.cornerVertexIndices = tags.corners.data();
    descriptor.cornerWeights = tags.corner_sharpness.data();
    descriptor.numHoles = (int)tags.holes.size();
    descriptor.holeIndices = tags.holes.data();
    Sdc::Options options;
    options.SetVtxBoundaryInterpolation(tags.interpolate_boundary == 1 ? Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER
                                                                       : Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
    options.SetCreasingMethod(Sdc::Options::CREASE_UNIFORM);
    using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    Far::TopologyRefiner *refiner = Factory::Create(descriptor, Factory::Options(Sdc::SCHEME_CATMARK, options));
    if (!refiner) {
        std::fprintf(stderr, "osd_limit: OpenSubdiv refused the topology of %s\n", argv[1]);
        return 1;
    }
    Far::TopologyRefiner::UniformOptions uniform(levels);
    uniform.fullTopologyInLastLevel = true;  // Limit() needs the finest level's neighbourhoods
    refiner->RefineUniform(uniform);
    std::vector<Point> all(refiner->GetNumVerticesTotal());
    std::copy(vertices.begin(), vertices.end(), all.begin());
    Far::PrimvarRefinerReal<double> primvar(*refiner);  // double weights, not the float default
    Point *source = all.data();
    for (int level = 1; level <= levels; ++level) {
        Point *destination = source + refiner->GetLevel(level - 1).GetNumVertices();
        primvar.Interpolate(level, source, destination);
        source = destination;
    }
    int finest = refiner->GetLevel(levels).GetNumVertices();
    std::vector<Point> limit(finest), tangent1(finest), tangent2(finest);
    primvar.Limit(source, limit, tangent1, tangent2);
    for (int v = 0; v < finest; ++v) {
        double *a = tangent1[v].p, *b = tangent2[v].p;
        double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
        double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (double &x : n) x = length > 0 ? x / length : 0;
        std::printf("%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", source[v].p[0], source[v].p[1],
                    source[v].p[2], limit[v].p[0], limit[v].p[1], limit[v].p[2], n[0], n[1], n[2]);
    }
    delete refiner;
    return 0;
}
