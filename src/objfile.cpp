// Kernels of pvtexmap.objfile (the data boundary): one pass over an OBJ file's text,
// and its lines of numbers written.
#include "common.hpp"

#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <system_error>

namespace pvtexmap {
namespace {

// Statement kinds the scan reports, and the kinds of a bad line.
constexpr int64_t kUseMaterial = 1, kMaterialLibrary = 2;
constexpr int64_t kBadV = 1, kBadVt = 2, kBadVn = 3, kBadCorner = 4;

// What scan_obj found (see there).
struct Scan {
    std::vector<double> v, vt, vn;
    std::vector<int64_t> corners, counts, statements;
    std::array<int64_t, 3> error{0, 0, 0};  // kind, start, end of the first bad text
};

// The text [at, end) of one line: words between blanks, '#' ends it.
struct Line {
    const char *text;
    size_t at, end;

    // Whitespace, and a backslash (between numbers it can only continue a line; the
    // names rest() gives keep theirs but at their ends).
    static bool blank(char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f' ||
               c == '\\';
    }
    // The next word [start, stop), or false at the end (or a comment).
    bool word(size_t &start, size_t &stop) {
        while (at < end && blank(text[at])) ++at;
        if (at >= end || text[at] == '#') return false;
        start = at;
        while (at < end && !blank(text[at]) && text[at] != '#') ++at;
        stop = at;
        return true;
    }
    // The rest of the line up to a comment, without its blanks around.
    std::pair<size_t, size_t> rest() {
        size_t s = at, e = at;
        while (e < end && text[e] != '#') ++e;
        while (s < e && blank(text[s])) ++s;
        while (e > s && blank(text[e - 1])) --e;
        return {s, e};
    }
};

bool same(const char *text, size_t start, size_t stop, const char *key) {
    const size_t length = std::strlen(key);
    return stop - start == length && std::memcmp(text + start, key, length) == 0;
}

// text[start, stop) as a number (a leading '+' allowed), or false.
bool parse(const char *text, size_t start, size_t stop, double &value) {
    if (start < stop && text[start] == '+') ++start;
    if (start >= stop) return false;
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
    auto [end, ec] = std::from_chars(text + start, text + stop, value);
    return ec == std::errc() && end == text + stop;
#else
    std::string word(text + start, stop - start);  // strtod: Python keeps LC_NUMERIC "C"
    char *end = nullptr;
    value = std::strtod(word.c_str(), &end);
    return end == word.c_str() + word.size();
#endif
}

bool parse(const char *text, size_t start, size_t stop, int64_t &value) {
    if (start < stop && text[start] == '+') ++start;
    auto [end, ec] = std::from_chars(text + start, text + stop, value);
    return start < stop && ec == std::errc() && end == text + stop;
}

// The first ``columns`` numbers of the line into ``out`` (missing ones 0, more ignored).
bool numbers(Line &line, int columns, std::vector<double> &out) {
    size_t start, stop;
    for (int k = 0; k < columns; ++k) {
        double value = 0.0;
        if (line.word(start, stop) && !parse(line.text, start, stop, value)) return false;
        out.push_back(value);
    }
    return true;
}

// Serves objfile.read: every v, vt and vn line's numbers (3, 2 and 3 of them, missing
// ones 0), every f line's corners (v, vt, vn as written, 1-based, 0 where not given;
// negative ones, relative to the lines before, made absolute) and its corner count,
// and (kind, faces before, start, end) of every usemtl and mtllib statement's text.
// Lines end at a newline not preceded by a backslash; '#' starts a comment; other
// statements are skipped. Stops at the first text that is not a number (error:
// kind, start, end of the line's text or of the corner).
Scan scan_obj(const char *text, size_t n) {
    Scan s;
    int64_t seen[3] = {0, 0, 0};  // v, vt, vn lines so far
    size_t at = 0;
    while (at < n) {
        size_t end = at;
        while (end < n) {
            if (text[end] == '\n') {
                size_t b = end;
                if (b > at && text[b - 1] == '\r') --b;
                if (!(b > at && text[b - 1] == '\\')) break;  // a backslash continues it
            }
            ++end;
        }
        Line line{text, at, end};
        at = end + 1;
        size_t start, stop;
        if (!line.word(start, stop)) continue;
        const size_t body = line.at;
        if (same(text, start, stop, "v") || same(text, start, stop, "vt") ||
            same(text, start, stop, "vn")) {
            const bool is_v = stop - start == 1, is_vt = !is_v && text[start + 1] == 't';
            if (!numbers(line, is_vt ? 2 : 3, is_v ? s.v : (is_vt ? s.vt : s.vn))) {
                s.error = {is_v ? kBadV : (is_vt ? kBadVt : kBadVn), (int64_t)body, (int64_t)end};
                return s;
            }
            ++seen[is_v ? 0 : (is_vt ? 1 : 2)];
        } else if (same(text, start, stop, "f")) {
            int64_t count = 0;
            while (line.word(start, stop)) {
                int64_t ids[3] = {0, 0, 0};
                size_t part = start;
                for (int k = 0; part <= stop; ++k) {
                    size_t slash = part;
                    while (slash < stop && text[slash] != '/') ++slash;
                    if (k < 3 && slash > part) {
                        if (!parse(text, part, slash, ids[k])) {
                            s.error = {kBadCorner, (int64_t)start, (int64_t)stop};
                            return s;
                        }
                        if (ids[k] < 0) ids[k] += seen[k] + 1;
                    }
                    part = slash + 1;
                }
                s.corners.insert(s.corners.end(), ids, ids + 3);
                ++count;
            }
            s.counts.push_back(count);
        } else if (same(text, start, stop, "usemtl") || same(text, start, stop, "mtllib")) {
            const int64_t kind = text[start] == 'u' ? kUseMaterial : kMaterialLibrary;
            auto [a, b] = line.rest();
            s.statements.insert(s.statements.end(),
                                {kind, (int64_t)s.counts.size(), (int64_t)a, (int64_t)b});
        }
    }
    return s;
}


// ``value`` as printf's "%.{precision}g" writes it (and "nan" for any NaN, as Python
// does); at most 32 characters.
char *write_number(char *at, double value, int precision) {
    if (std::isnan(value)) {
        std::memcpy(at, "nan", 3);
        return at + 3;
    }
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
    return std::to_chars(at, at + 32, value, std::chars_format::general, precision).ptr;
#else
    return at + std::snprintf(at, 32, "%.*g", precision, value);  // LC_NUMERIC is "C"
#endif
}

char *write_number(char *at, int64_t value, int) { return std::to_chars(at, at + 32, value).ptr; }

// Serves objfile.write: the rows of ``values`` (R, K) as text, row r being
// parts[0] values[r, 0] parts[1] ... values[r, K - 1] parts[K]; floats as "%.{precision}g".
template <class T>
nb::bytes format_rows(const In &values_, const std::vector<std::string> &parts, int precision) {
    auto values = in<T>(values_, "values", 2);
    if ((int64_t)parts.size() != values.cols + 1)
        throw nb::type_error("format_rows: one part more than values per row");
    size_t fixed = 0;
    for (const std::string &part : parts) fixed += part.size();
    const int64_t rows = values.rows, cols = values.cols;
    const int chunks = (int)std::max<int64_t>(1, std::min<int64_t>(max_threads() * 4, rows / 4096));
    std::vector<std::string> text(chunks);
    {
        nb::gil_scoped_release release;
#pragma omp parallel for schedule(dynamic)
        for (int c = 0; c < chunks; ++c) {
            const int64_t lo = c * rows / chunks, hi = (c + 1) * rows / chunks;
            std::string &out = text[c];
            out.resize((size_t)(hi - lo) * (fixed + 32 * (size_t)cols));
            char *at = out.data();
            for (int64_t r = lo; r < hi; ++r) {
                for (int64_t k = 0; k < cols; ++k) {
                    std::memcpy(at, parts[k].data(), parts[k].size());
                    at = write_number(at + parts[k].size(), values(r, k), precision);
                }
                std::memcpy(at, parts[cols].data(), parts[cols].size());
                at += parts[cols].size();
            }
            out.resize((size_t)(at - out.data()));
        }
    }
    size_t total = 0;
    for (const std::string &t : text) total += t.size();
    std::string joined;
    joined.reserve(total);
    for (const std::string &t : text) joined += t;
    return nb::bytes(joined.data(), joined.size());
}

}  // namespace

void bind_objfile(nb::module_ &m) {
    m.def("scan_obj", [](nb::bytes text) {
        Scan s;
        {
            nb::gil_scoped_release release;
            s = scan_obj(text.c_str(), text.size());
        }
        return nb::make_tuple(to_numpy(std::move(s.v)), to_numpy(std::move(s.vt)),
                              to_numpy(std::move(s.vn)), to_numpy(std::move(s.corners)),
                              to_numpy(std::move(s.counts)), to_numpy(std::move(s.statements)),
                              s.error);
    }, "text"_a, "Serves objfile.read: (v, vt, vn, corners, counts, statements, error), flat.");
    m.def("format_rows", [](const In &values, const std::vector<std::string> &parts, int precision) {
        if (is_dtype<int64_t>(values)) return format_rows<int64_t>(values, parts, precision);
        return with_float(values, "values", [&](auto f) {
            return format_rows<decltype(f)>(values, parts, precision);
        });
    }, "values"_a, "parts"_a, "precision"_a);
}

}  // namespace pvtexmap
