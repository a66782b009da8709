// Kernels of pvtexmap.objfile (the data boundary): one pass over an OBJ file's text,
// and its lines of numbers written.
#include "common.hpp"

#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <charconv>
#include <iomanip>
#include <locale>
#include <sstream>
#include <string_view>
#include <system_error>
#include <unordered_map>

namespace pvtexmap {
namespace {

// The kinds of a bad line or corner.
constexpr int64_t kBadV = 1, kBadVt = 2, kBadVn = 3, kBadCorner = 4, kNoVertex = 5,
                  kZeroIndex = 6, kBeforeStart = 7, kPastEnd = 8;

// What scan_obj found (see there).
struct Scan {
    std::vector<double> v, vt, vn;
    std::vector<int64_t> corners, counts;
    // (start, end) of every mtllib statement's text; (faces before, name) of every usemtl
    // that names one, its name numbered in order of first use, and (start, end) of the
    // first text of each name: a file may switch materials 10^5 times, so each name is
    // made a string once
    std::vector<int64_t> libraries, uses, names;
    std::unordered_map<std::string_view, int64_t> name_ids;
    // The first bad text: kind, start of its line, start and end of the text, and for an
    // index: its column (0 v, 1 vt, 2 vn), the index as written and the lines it may refer to.
    std::array<int64_t, 7> error{0, 0, 0, 0, 0, 0, 0};
    // The first v, vt or vn line with a NaN or infinity: kind (kBadV...), start of the
    // line, start and end of its numbers.
    std::array<int64_t, 4> nonfinite{0, 0, 0, 0};
    std::array<int64_t, 3> largest{0, 0, 0};  // the largest positive v, vt, vn index
};

// The text [at, end) of one line: words between blanks, '#' ends it.
struct Line {
    const char *text;
    size_t at, end;

    // Whitespace at text[i], or a backslash that continues the line (before its newline).
    bool blank(size_t i) const {
        const char c = text[i];
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f') return true;
        return c == '\\' && ((i + 1 < end && text[i + 1] == '\n') ||
                             (i + 2 < end && text[i + 1] == '\r' && text[i + 2] == '\n'));
    }
    // The next word [start, stop), or false at the end (or a comment).
    bool word(size_t &start, size_t &stop) {
        while (at < end && blank(at)) ++at;
        if (at >= end || text[at] == '#') return false;
        start = at;
        while (at < end && !blank(at) && text[at] != '#') ++at;
        stop = at;
        return true;
    }
    // The rest of the line up to a comment, without its blanks around.
    std::pair<size_t, size_t> rest() {
        size_t s = at, e = at;
        while (e < end && text[e] != '#') ++e;
        while (s < e && blank(s)) ++s;
        while (e > s && blank(e - 1)) --e;
        return {s, e};
    }
};

bool same(const char *text, size_t start, size_t stop, const char *key) {
    const size_t length = std::strlen(key);
    return stop - start == length && std::memcmp(text + start, key, length) == 0;
}

// Past one leading '+' (from_chars takes only '-'); nullptr where nothing is left or
// another sign follows it.
const char *unsigned_start(const char *first, const char *last) {
    const bool plus = first < last && *first == '+';
    first += plus;
    if (first >= last || (plus && (*first == '-' || *first == '+'))) return nullptr;
    return first;
}

// What a decimal too large or too small for a double stands for, as Python's float()
// reads it: +-inf, or +-0.0. Its decimal exponent decides: that of its first nonzero
// digit plus the one written after 'e'.
double out_of_range(const char *first, const char *last) {
    const bool negative = *first == '-';
    const char *mark = std::find_if(first, last, [](char c) { return c == 'e' || c == 'E'; });
    int64_t written = 0;  // clamped to +-2**31: far beyond any double either way
    if (mark < last) {
        const char *e = mark + 1 + (mark + 1 < last && mark[1] == '+');
        if (std::from_chars(e, last, written).ec == std::errc::result_out_of_range)
            written = *e == '-' ? INT32_MIN : INT32_MAX;
        written = std::clamp<int64_t>(written, INT32_MIN, INT32_MAX);
    }
    const char *point = std::find(first, mark, '.');
    const char *digit = std::find_if(first, mark, [](char c) { return c >= '1' && c <= '9'; });
    const int64_t order = digit < point ? point - digit - 1 : -(digit - point);
    const double value = order + written > 0 ? std::numeric_limits<double>::infinity() : 0.0;
    return negative ? -value : value;
}

// text[start, stop) as a number (a leading '+' allowed), or false.
bool parse(const char *text, size_t start, size_t stop, double &value) {
    const char *first = unsigned_start(text + start, text + stop), *last = text + stop;
    if (first == nullptr) return false;
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
    auto [end, ec] = std::from_chars(first, last, value);
    if (ec == std::errc::result_out_of_range && end == last) value = out_of_range(first, last);
    return (ec == std::errc() || ec == std::errc::result_out_of_range) && end == last;
#else
    std::istringstream in(std::string(first, last));  // the "C" locale, whatever the process's
    in.imbue(std::locale::classic());
    in >> value;
    return !in.fail() && in.peek() == std::char_traits<char>::eof();
#endif
}

bool parse(const char *text, size_t start, size_t stop, int64_t &value) {
    const char *first = unsigned_start(text + start, text + stop), *last = text + stop;
    if (first == nullptr) return false;
    auto [end, ec] = std::from_chars(first, last, value);
    return ec == std::errc() && end == last;
}

// The first ``columns`` numbers of the line into ``out`` (missing ones 0, more ignored);
// ``finite`` is cleared by a NaN or an infinity, or (``single``) a number past a
// float's range (objfile stores vt and vn as float32).
bool numbers(Line &line, int columns, bool single, std::vector<double> &out, bool &finite) {
    size_t start, stop;
    for (int k = 0; k < columns; ++k) {
        double value = 0.0;
        if (line.word(start, stop) && !parse(line.text, start, stop, value)) return false;
        finite = finite && std::fabs(value) <= (single ? std::numeric_limits<float>::max()
                                                       : std::numeric_limits<double>::max());
        out.push_back(value);
    }
    return true;
}

// Serves objfile.read: every v, vt and vn line's numbers (3, 2 and 3 of them, missing
// ones 0), every f line's corners (v, vt, vn, 0-based, -1 where not given; negative ones,
// relative to the lines before, made absolute) and its corner count, and the mtllib and
// usemtl statements (see Scan). Lines end at a newline not preceded by a backslash; '#'
// starts a comment; other statements are skipped. Stops at the first text that is not a number, a corner without a vertex, an index 0,
// one before the first line or (positive) past ``limits`` (see Scan::error); notes the
// first line with a number that is not finite.
Scan scan_obj(const char *text, size_t n, const std::array<int64_t, 3> &limits) {
    Scan s;
    int64_t seen[3] = {0, 0, 0};     // v, vt, vn lines so far
    int64_t largest[3] = {0, 0, 0};  // Scan::largest, kept here (in registers) until the end
    size_t at = 0;
    while (at < n) {
        const size_t begin = at;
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
            const int64_t kind = is_v ? kBadV : (is_vt ? kBadVt : kBadVn);
            bool finite = true;
            if (!numbers(line, is_vt ? 2 : 3, !is_v, is_v ? s.v : (is_vt ? s.vt : s.vn), finite)) {
                s.error = {kind, (int64_t)begin, (int64_t)body, (int64_t)end, 0, 0, 0};
                return s;
            }
            if (!finite && s.nonfinite[0] == 0)
                s.nonfinite = {kind, (int64_t)begin, (int64_t)body, (int64_t)end};
            ++seen[kind - kBadV];
        } else if (same(text, start, stop, "f")) {
            int64_t count = 0;
            while (line.word(start, stop)) {
                int64_t ids[3] = {0, 0, 0};
                size_t part = start;
                for (int k = 0; part <= stop; ++k) {
                    if (k == 3) {  // a third '/'
                        s.error = {kBadCorner, (int64_t)begin, (int64_t)start, (int64_t)stop,
                                   0, 0, 0};
                        return s;
                    }
                    size_t slash = part;
                    while (slash < stop && text[slash] != '/') ++slash;
                    if (slash > part) {
                        int64_t written = 0, problem = 0;
                        if (!parse(text, part, slash, written)) {
                            problem = kBadCorner;
                        } else if (written == 0) {
                            problem = kZeroIndex;
                        } else if (written < 0) {
                            ids[k] = written + seen[k] + 1;  // -1: the line just before
                            if (ids[k] <= 0) problem = kBeforeStart;
                        } else {
                            ids[k] = written;
                            largest[k] = std::max(largest[k], written);
                            if (written > limits[k]) problem = kPastEnd;
                        }
                        if (problem) {
                            s.error = {problem, (int64_t)begin, (int64_t)start, (int64_t)stop, k,
                                       written, problem == kPastEnd ? limits[k] : seen[k]};
                            return s;
                        }
                    }
                    part = slash + 1;
                }
                if (ids[0] == 0) {
                    s.error = {kNoVertex, (int64_t)begin, (int64_t)start, (int64_t)stop, 0, 0, 0};
                    return s;
                }
                // 0-based from here (-1: not given), as objfile indexes with them
                s.corners.insert(s.corners.end(), {ids[0] - 1, ids[1] - 1, ids[2] - 1});
                ++count;
            }
            s.counts.push_back(count);
        } else if (same(text, start, stop, "mtllib")) {
            auto [a, b] = line.rest();
            s.libraries.insert(s.libraries.end(), {(int64_t)a, (int64_t)b});
        } else if (same(text, start, stop, "usemtl")) {
            auto [a, b] = line.rest();
            if (a == b) continue;  // "usemtl" alone names nothing
            auto [it, added] = s.name_ids.try_emplace(std::string_view(text + a, b - a),
                                                      (int64_t)s.name_ids.size());
            if (added) s.names.insert(s.names.end(), {(int64_t)a, (int64_t)b});
            s.uses.insert(s.uses.end(), {(int64_t)s.counts.size(), it->second});
        }
    }
    s.largest = {largest[0], largest[1], largest[2]};
    return s;
}

// scan_obj over the whole text; a positive index may refer to a line further on, so
// indices past the final counts are looked for (by a second scan) only when the largest
// of them says one is there.
Scan scan_obj(const char *text, size_t n) {
    constexpr int64_t kAny = std::numeric_limits<int64_t>::max();
    Scan s = scan_obj(text, n, {kAny, kAny, kAny});
    if (s.error[0]) return s;
    const std::array<int64_t, 3> counts{(int64_t)s.v.size() / 3, (int64_t)s.vt.size() / 2,
                                        (int64_t)s.vn.size() / 3};
    for (int k = 0; k < 3; ++k)
        if (s.largest[k] > counts[k]) return scan_obj(text, n, counts);
    return s;
}


// ``value`` as printf's "%.{precision}g" writes it (and "nan" for any NaN, as Python
// does), precision 1 to 17; at most 32 characters.
char *write_number(char *at, double value, int precision) {
    if (std::isnan(value)) {
        std::memcpy(at, "nan", 3);
        return at + 3;
    }
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
    return std::to_chars(at, at + 32, value, std::chars_format::general, precision).ptr;
#else
    std::ostringstream out;  // the "C" locale, whatever the process's
    out.imbue(std::locale::classic());
    out << std::setprecision(precision) << value;
    const std::string text = out.str();
    std::memcpy(at, text.data(), text.size());
    return at + text.size();
#endif
}

template <class T, std::enable_if_t<std::is_integral_v<T>, int> = 0>
char *write_number(char *at, T value, int) {
    return std::to_chars(at, at + 32, value).ptr;
}

// Serves objfile.write: the rows of ``values`` (R, K) as text, row r being
// parts[0] values[r, 0] parts[1] ... values[r, K - 1] parts[K]; floats as "%.{precision}g".
template <class T>
nb::bytes format_rows(const In &values_, const std::vector<std::string> &parts, int precision) {
    auto values = in<T>(values_, "values", 2);
    if ((int64_t)parts.size() != values.cols + 1)
        throw nb::type_error("format_rows: one part more than values per row");
    if (precision < 1 || precision > 17) throw nb::value_error("format_rows: precision is 1 to 17");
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
                              to_numpy(std::move(s.counts)), to_numpy(std::move(s.libraries)),
                              to_numpy(std::move(s.uses)), to_numpy(std::move(s.names)),
                              s.error, s.nonfinite);
    }, "text"_a,
    "Serves objfile.read: (v, vt, vn, corners, counts, libraries, uses, names, error, "
    "nonfinite), flat.");
    m.def("format_rows", [](const In &values, const std::vector<std::string> &parts, int precision) {
        if (is_dtype<int64_t>(values)) return format_rows<int64_t>(values, parts, precision);
        if (is_dtype<uint64_t>(values)) return format_rows<uint64_t>(values, parts, precision);
        return with_float(values, "values", [&](auto f) {
            return format_rows<decltype(f)>(values, parts, precision);
        });
    }, "values"_a, "parts"_a, "precision"_a);
}

}  // namespace pvtexmap
