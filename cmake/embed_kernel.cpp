// Build-time tool: turns one OpenCL source into a C++ translation unit holding its text, with every
// `#include "x.clh"` (relative to the kernels folder) expanded in place, so the device compiler
// needs no include path, and `#line` directives so that build-log lines name the real files.
// Usage: embed_kernel INPUT.cl OUTPUT.cpp SYMBOL KERNEL_DIR
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

void Expand(const fs::path& file, const fs::path& kernel_dir, std::set<fs::path>& seen,
            std::ostringstream& out) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot read " + file.string());
    const std::string rel = fs::relative(file, kernel_dir).generic_string();
    static const std::regex include(R"(^\s*#\s*include\s+"([^"]+)\")");
    out << "#line 1 \"" << rel << "\"\n";
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
        ++line_no;
        std::smatch m;
        if (!std::regex_search(line, m, include)) {
            out << line << "\n";
            continue;
        }
        const fs::path inc = fs::weakly_canonical(kernel_dir / m[1].str());
        if (!fs::exists(inc)) {
            throw std::runtime_error(file.string() + ":" + std::to_string(line_no) +
                                     ": included file '" + m[1].str() + "' not found");
        }
        if (seen.insert(inc).second) Expand(inc, kernel_dir, seen, out);
        out << "#line " << line_no + 1 << " \"" << rel << "\"\n";
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 5) {
        std::cerr << "usage: embed_kernel INPUT.cl OUTPUT.cpp SYMBOL KERNEL_DIR\n";
        return 2;
    }
    try {
        const fs::path kernel_dir = fs::weakly_canonical(argv[4]);
        std::set<fs::path> seen;
        std::ostringstream text;
        Expand(fs::weakly_canonical(argv[1]), kernel_dir, seen, text);
        const std::string body = text.str();
        if (body.find(")VOLARTCL\"") != std::string::npos)
            throw std::runtime_error(std::string(argv[1]) + " contains the delimiter )VOLARTCL\"");
        const fs::path output = argv[2];
        const fs::path temp = output.string() + ".tmp";
        {
            std::ofstream out(temp);
            out << "// Generated from " << argv[1] << " by cmake/embed_kernel.cpp. Do not edit.\n"
                << "extern const char " << argv[3] << "[];\n"
                << "const char " << argv[3] << "[] = R\"VOLARTCL(" << body << ")VOLARTCL\";\n";
            if (!out) throw std::runtime_error("cannot write " + temp.string());
        }
        fs::rename(temp, output);
    } catch (const std::exception& e) {
        std::cerr << "embed_kernel: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
