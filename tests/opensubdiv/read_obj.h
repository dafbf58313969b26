// Minimal OBJ reading for the OpenSubdiv helper programs of g1cc's tests and benchmarks (not part
// of g1cc): v and f lines (1-based or negative indices), and the OpenSubdiv tags g1cc applies,
// read the way OpenSubdiv's own regression reader (regression/common/far_utils.h) reads them:
// `t crease` vertex pairs with one sharpness or one per pair, `t corner` vertices likewise,
// `t hole` faces, `t interpolateboundary` 1 (edges and corners) or 2 (edges only).
#pragma once
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

struct ObjTags {
    std::vector<int> crease_pairs;
    std::vector<float> crease_sharpness;
    std::vector<int> corners;
    std::vector<float> corner_sharpness;
    std::vector<int> holes;
    int interpolate_boundary = 2;
};

template <class POINT>
bool read_obj(char const *path, std::vector<POINT> &vertices, std::vector<int> &sizes, std::vector<int> &indices,
              ObjTags *tags = nullptr) {
    std::ifstream in(path);
    if (!in) return false;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string key;
        words >> key;
        if (key == "v") {
            POINT q;
            words >> q.p[0] >> q.p[1] >> q.p[2];
            vertices.push_back(q);
        } else if (key == "f") {
            std::string token;
            int count = 0;
            while (words >> token) {
                int index = std::stoi(token.substr(0, token.find('/')));
                indices.push_back(index > 0 ? index - 1 : (int)vertices.size() + index);
                ++count;
            }
            sizes.push_back(count);
        } else if (key == "t" && tags) {
            std::string name, counts;
            words >> name >> counts;
            int nint = 0, nfloat = 0, nstring = 0;
            std::sscanf(counts.c_str(), "%d/%d/%d", &nint, &nfloat, &nstring);
            std::vector<int> ints(nint);
            std::vector<float> floats(nfloat);
            for (int &i : ints) words >> i;
            for (float &x : floats) words >> x;
            auto sharpness = [&](int j) { return nfloat > 1 ? floats[j] : floats[0]; };
            if (name == "crease") {
                for (int j = 0; j + 1 < nint; j += 2) {
                    tags->crease_pairs.push_back(ints[j]);
                    tags->crease_pairs.push_back(ints[j + 1]);
                    tags->crease_sharpness.push_back(sharpness(j / 2));
                }
            } else if (name == "corner") {
                for (int j = 0; j < nint; ++j) {
                    tags->corners.push_back(ints[j]);
                    tags->corner_sharpness.push_back(sharpness(j));
                }
            } else if (name == "hole") {
                tags->holes.insert(tags->holes.end(), ints.begin(), ints.end());
            } else if (name == "interpolateboundary" && nint == 1) {
                tags->interpolate_boundary = ints[0];
            }
        }
    }
    return true;
}
