#include "calibration/impact_tests.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/units.hpp"

namespace st::calibration {

SorterBoxes::SorterBoxes(std::vector<double> upper_edges) : m_upper(std::move(upper_edges)) {
  if (m_upper.size() < 2) throw std::invalid_argument("sorter boxes: at least two edges (fines box and one more)");
  for (std::size_t b = 0; b < m_upper.size(); ++b)
    if (!(m_upper[b] > 0.0) || (b > 0 && !(m_upper[b] > m_upper[b - 1])))
      throw std::invalid_argument("sorter boxes: edges positive and strictly increasing");
}

SorterBoxes SorterBoxes::standard() { return SorterBoxes({6.3e-3, 10e-3, 16e-3, 25e-3, 40e-3, 50e-3, 100e-3}); }

std::string SorterBoxes::label(std::size_t b) const {
  if (b == 0) return fmt::format("<{:g} mm", m_upper[0] * 1e3);
  return fmt::format("{:g}-{:g} mm", lower(b) * 1e3, upper(b) * 1e3);
}

std::optional<std::size_t> SorterBoxes::find(double lo, double hi) const {
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(std::abs(a), std::abs(b)); };
  for (std::size_t b = 0; b < size(); ++b)
    if (same(lower(b), lo) && (same(upper(b), hi) || (std::isinf(hi) && b + 1 == size()))) return b;
  return std::nullopt;
}

namespace {

struct Field {
  std::string text;
  int column = 1;  // 1-based character column of the field start
};

std::vector<Field> split_csv(const std::string& line) {
  std::vector<Field> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    std::string f = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    std::size_t lead = 0;
    while (lead < f.size() && (f[lead] == ' ' || f[lead] == '\t')) ++lead;
    std::size_t end = f.size();
    while (end > lead && (f[end - 1] == ' ' || f[end - 1] == '\t' || f[end - 1] == '\r')) --end;
    std::string t = f.substr(lead, end - lead);
    if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
    out.push_back(Field{t, static_cast<int>(start + lead + 1)});
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

[[noreturn]] void fail_at(const std::string& file, std::size_t row, int column, const std::string& what,
                          const std::string& expected, const std::string& found) {
  throw core::ConfigError(core::Location{file, static_cast<int>(row), column}, what, expected, found);
}

struct Column {
  int index = -1;
  std::string unit;
};

}  // namespace

ImpactSeries parse_impact_csv(const std::string& text, const std::string& name, const SorterBoxes& boxes) {
  ImpactSeries series;
  series.file = name;
  std::istringstream in(text);
  std::string line;
  std::size_t row = 0;
  std::map<std::string, Column> cols;
  std::vector<std::string> header_names;
  bool have_header = false;
  const std::size_t nb = boxes.size();
  auto mass_col = [](std::size_t b) { return fmt::format("m{}", b + 1); };
  std::size_t header_row = 0;
  std::size_t header_fields = 0;
  while (std::getline(in, line)) {
    ++row;
    if (row == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark (spreadsheet exports)
    std::string trimmed = line;
    trimmed.erase(0, trimmed.find_first_not_of(" \t\r"));
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::vector<Field> fields = split_csv(line);
    if (!have_header) {
      have_header = true;
      header_row = row;
      header_fields = fields.size();
      for (std::size_t k = 0; k < fields.size(); ++k) {
        std::string key = fields[k].text, unit;
        const auto br = key.find('[');
        if (br != std::string::npos) {
          const auto close = key.find(']', br);
          if (close == std::string::npos)
            fail_at(name, row, fields[k].column, "header", "a column name with an optional unit in brackets",
                    "'" + fields[k].text + "'");
          unit = key.substr(br + 1, close - br - 1);
          key = key.substr(0, br);
          while (!key.empty() && key.back() == ' ') key.pop_back();
        }
        std::transform(key.begin(), key.end(), key.begin(), [](unsigned char ch) { return std::tolower(ch); });
        std::vector<std::string> known = {"shot", "batch", "fraction", "m0", "v", "pressure", "level"};
        for (std::size_t b = 0; b < nb; ++b) known.push_back(mass_col(b));
        if (std::find(known.begin(), known.end(), key) == known.end())
          fail_at(name, row, fields[k].column, "header",
                  fmt::format("a known column (closest: '{}'; {} sorter boxes give m1..m{})", core::closest(key, known), nb, nb),
                  "'" + fields[k].text + "'");
        if (cols.count(key)) fail_at(name, row, fields[k].column, "header", "each column once", "a second '" + key + "'");
        cols[key] = Column{static_cast<int>(k), unit};
      }
      std::vector<std::string> required = {"fraction", "m0", "v"};
      for (std::size_t b = 0; b < nb; ++b) required.push_back(mass_col(b));
      for (const auto& r : required)
        if (!cols.count(r))
          fail_at(name, row, 1, "header",
                  fmt::format("a column '{}' (required: fraction, m0, v, m1..m{} for {} sorter boxes)", r, nb, nb),
                  "no such column");
      // validate units once
      for (const auto& [key, c] : cols) {
        if (c.unit.empty()) continue;
        const std::string dim = key == "v" ? "speed" : key == "pressure" ? "pressure" : (key == "m0" || key[0] == 'm') ? "mass" : "";
        if (dim.empty())
          fail_at(name, row, fields[static_cast<std::size_t>(c.index)].column, "header", "no unit for column '" + key + "'",
                  "[" + c.unit + "]");
        try {
          core::find_unit(dim, c.unit);
        } catch (const core::UnitError& e) {
          fail_at(name, row, fields[static_cast<std::size_t>(c.index)].column, "header", e.what(), "[" + c.unit + "]");
        }
      }
      continue;
    }
    if (fields.size() > header_fields)
      fail_at(name, row, fields[header_fields].column, "row",
              fmt::format("{} fields as in the header (line {})", header_fields, header_row), fmt::format("{} fields", fields.size()));
    Shot s;
    s.row = row;
    auto field = [&](const std::string& key) -> const Field& {
      const int k = cols.at(key).index;
      if (static_cast<std::size_t>(k) >= fields.size())
        fail_at(name, row, static_cast<int>(line.size()) + 1, "column '" + key + "'",
                fmt::format("{} fields as in the header (line {})", cols.size(), header_row),
                fmt::format("{} fields", fields.size()));
      return fields[static_cast<std::size_t>(k)];
    };
    auto number = [&](const std::string& key, const std::string& dim, const std::string& def_unit) {
      const Field& f = field(key);
      const std::string unit = cols.at(key).unit.empty() ? def_unit : cols.at(key).unit;
      if (f.text.empty()) fail_at(name, row, f.column, "column '" + key + "'", "a number", "an empty field");
      try {
        std::size_t used = 0;
        const double x = std::stod(f.text, &used);
        if (used != f.text.size() || !std::isfinite(x)) throw std::invalid_argument("");
        return core::parse_quantity(fmt::format("{:.17g} {}", x, unit), dim, unit);
      } catch (const std::exception&) {
        fail_at(name, row, f.column, "column '" + key + "'", "a number (in " + unit + ")", "'" + f.text + "'");
      }
    };
    s.id = cols.count("shot") ? field("shot").text : fmt::format("row {}", row);
    if (cols.count("batch")) s.batch = field("batch").text;
    {
      const Field& f = field("fraction");
      std::string t = f.text;
      const auto mm = t.find("mm");
      if (mm != std::string::npos) t = t.substr(0, mm);
      double lo = 0.0, hi = 0.0;
      bool ok = false;
      try {
        if (!t.empty() && t[0] == '>') {
          lo = std::stod(t.substr(1)) * 1e-3;
          hi = INFINITY;
          ok = true;
        } else {
          const auto dash = t.find('-', 1);
          if (dash != std::string::npos) {
            lo = std::stod(t.substr(0, dash)) * 1e-3;
            hi = std::stod(t.substr(dash + 1)) * 1e-3;
            ok = true;
          }
        }
      } catch (const std::exception&) {
        ok = false;
      }
      if (!ok) fail_at(name, row, f.column, "column 'fraction'", "a size fraction such as '25-40' or '25-40 mm' or '>50'",
                       "'" + f.text + "'");
      const auto b = boxes.find(lo, hi);
      if (!b || *b == 0) {
        std::string list;
        for (std::size_t k = 1; k < nb; ++k) list += (list.empty() ? "" : ", ") + boxes.label(k);
        fail_at(name, row, f.column, "column 'fraction'", "one of the sorter boxes above the fines (" + list + ")",
                "'" + f.text + "'");
      }
      s.fraction = *b;
    }
    s.m0 = number("m0", "mass", "g");
    if (!(s.m0 > 0.0)) fail_at(name, row, field("m0").column, "column 'm0'", "a positive initial mass", "'" + field("m0").text + "'");
    s.v = number("v", "speed", "m/s");
    if (s.v < 0.0) fail_at(name, row, field("v").column, "column 'v'", "a non-negative impact velocity", "'" + field("v").text + "'");
    s.m.resize(nb);
    for (std::size_t b = 0; b < nb; ++b) {
      const std::string key = mass_col(b);
      s.m[b] = number(key, "mass", "g");
      if (s.m[b] < 0.0) fail_at(name, row, field(key).column, "column '" + key + "'", "a non-negative fragment mass",
                                "'" + field(key).text + "'");
      if (s.m[b] > 1.05 * s.m0)
        fail_at(name, row, field(key).column, "column '" + key + "'",
                "a fragment mass at most m0 (+5 % weighing tolerance): columns swapped or units mixed up?",
                fmt::format("'{}' with m0 = '{}'", field(key).text, field("m0").text));
    }
    if (cols.count("pressure")) s.pressure = number("pressure", "pressure", "bar");
    if (cols.count("level")) s.level = field("level").text;
    series.shots.push_back(std::move(s));
  }
  if (!have_header) fail_at(name, row == 0 ? 1 : row, 1, "header", "a header row (fraction, m0, v, m1..)", "an empty file");
  if (series.shots.empty()) fail_at(name, row, 1, "data", "at least one shot", "a header only");
  return series;
}

ImpactSeries read_impact_csv(const std::string& path, const SorterBoxes& boxes) {
  std::ifstream in(path);
  if (!in) throw core::ConfigError(core::Location{path, 0, 0}, "", "a readable impact-test CSV file", "no such file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_impact_csv(ss.str(), path, boxes);
}

void write_impact_csv(const std::string& path, const ImpactSeries& series, const SorterBoxes& boxes,
                      const std::string& comment) {
  bool any_pressure = false, any_batch = false;
  for (const auto& s : series.shots) {
    any_pressure |= s.pressure.has_value();
    any_batch |= !s.batch.empty();
  }
  core::write_file_atomically(path, [&](std::ostream& o) {
    std::istringstream c(comment);
    std::string l;
    while (std::getline(c, l)) o << "# " << l << "\n";
    o << "shot," << (any_batch ? "batch," : "") << "fraction," << (any_pressure ? "pressure [bar]," : "") << "m0 [g],v [m/s]";
    for (std::size_t b = 0; b < boxes.size(); ++b) o << ",m" << b + 1 << " [g]";
    o << "\n";
    for (const auto& s : series.shots) {
      const std::string frac = s.fraction + 1 == boxes.size() && std::isinf(boxes.upper(s.fraction))
                                   ? fmt::format(">{:g}", boxes.lower(s.fraction) * 1e3)
                                   : fmt::format("{:g}-{:g}", boxes.lower(s.fraction) * 1e3, boxes.upper(s.fraction) * 1e3);
      o << s.id << "," << (any_batch ? s.batch + "," : "") << frac << ","
        << (any_pressure ? fmt::format("{:.3f},", s.pressure.value_or(0.0) / 1e5) : "") << fmt::format("{:.3f},{:.3f}", s.m0 * 1e3, s.v);
      for (double m : s.m) o << fmt::format(",{:.3f}", m * 1e3);
      o << "\n";
    }
  });
}

}  // namespace st::calibration
