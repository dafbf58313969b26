// Minimal OBJ reading (v and f lines, 1-based or negative indices) for the OpenSubdiv helper
// programs of g1cc's tests and benchmarks; not part of g1cc.
#pragma once
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

template <class POINT>
bool read_obj(char const *path, std::vector<POINT> &vertices, std::vector<int> &sizes, std::vector<int> &indices) {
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
        }
    }
    return true;
}
