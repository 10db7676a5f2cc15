#include "campaign_outputs.hpp"

#include "command_inputs.hpp"

#include <H5Cpp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "common/yaml_reader.hpp"
#include "lab_formats/lvm.hpp"
#include "sweep.hpp"

namespace fs = std::filesystem;

namespace rig_app {

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  q += '"';
  return q;
}

// A finished job's steps.csv, column by column.
struct JobSteps {
  protocols::SweepJob job;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  // [column][row]
  const std::vector<double>& column(const std::string& name) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == name) return values[c];
    throw common::InputError("steps.csv has no column " + name);
  }
};

std::vector<JobSteps> read_finished_jobs(const protocols::Sweep& w, const fs::path& out) {
  std::vector<JobSteps> jobs;
  for (const auto& j : w.jobs()) {
    const fs::path dir = out / "points" / job_name(j);
    if (!fs::exists(dir / "job_done")) continue;
    std::ifstream f(dir / "steps.csv");
    std::string line;
    if (!std::getline(f, line)) continue;
    JobSteps s;
    s.job = j;
    s.columns = formats::split_csv_fields(line, ',');
    s.values.resize(s.columns.size());
    while (std::getline(f, line)) {
      const auto row = formats::split_csv_fields(line, ',');
      for (std::size_t c = 0; c < s.columns.size(); ++c)
        s.values[c].push_back(c < row.size() && !row[c].empty() ? std::strtod(row[c].c_str(), nullptr) : std::nan(""));
    }
    jobs.push_back(std::move(s));
  }
  return jobs;
}

const char* const kQuantities[] = {"h_over_d", "wall_force_norm", "base_force_norm", "dem_wall_norm", "dem_base_norm"};
constexpr int kQuantityCount = 5;

struct SummaryRow {
  int point = 0, step = 0, realizations = 0;
  double mean[kQuantityCount], sd[kQuantityCount], se[kQuantityCount];  // sd, se NaN for one realization
};

std::vector<SummaryRow> summarise(const std::vector<JobSteps>& jobs) {
  // point -> step -> quantity -> values over realizations
  std::map<int, std::map<int, std::vector<std::vector<double>>>> v;
  for (const auto& s : jobs) {
    const auto& step = s.column("step");
    const auto& mass = s.column("loaded_mass_kg");
    const std::vector<double>* direct[] = {&s.column("h_over_d"), &s.column("wall_force_norm"), &s.column("base_force_norm"),
                                           &s.column("dem_wall_force_kg"), &s.column("dem_base_force_kg")};
    for (std::size_t r = 0; r < step.size(); ++r) {
      auto& q = v[s.job.point][static_cast<int>(step[r])];
      q.resize(kQuantityCount);
      for (int k = 0; k < kQuantityCount; ++k) q[k].push_back((*direct[k])[r] / (k >= 3 ? mass[r] : 1.0));
    }
  }
  std::vector<SummaryRow> rows;
  for (const auto& [p, steps] : v)
    for (const auto& [step, q] : steps) {
      SummaryRow row;
      row.point = p;
      row.step = step;
      row.realizations = static_cast<int>(q[0].size());
      for (int k = 0; k < kQuantityCount; ++k) {
        const auto& x = q[k];
        double mean = 0.0, ss = 0.0;
        for (double a : x) mean += a;
        mean /= static_cast<double>(x.size());
        for (double a : x) ss += (a - mean) * (a - mean);
        row.mean[k] = mean;
        row.sd[k] = x.size() > 1 ? std::sqrt(ss / static_cast<double>(x.size() - 1)) : std::nan("");
        row.se[k] = row.sd[k] / std::sqrt(static_cast<double>(x.size()));
      }
      rows.push_back(row);
    }
  return rows;
}

void write_summary_csv(const protocols::Sweep& w, const std::vector<SummaryRow>& rows, const fs::path& path) {
  const fs::path tmp = path.string() + ".part";
  {
    std::ofstream f(tmp);
    f << "point";
    for (const auto& a : w.axes) f << "," << csv_field(a.key);
    f << ",step,realizations";
    for (const char* q : kQuantities) f << "," << q << "_mean," << q << "_sd," << q << "_se";
    f << "\n";
    for (const auto& row : rows) {
      f << row.point + 1;
      for (const auto& x : w.point_values(row.point)) f << "," << csv_field(x);
      f << "," << row.step << "," << row.realizations;
      for (int k = 0; k < kQuantityCount; ++k) {
        char buf[96];
        if (row.realizations > 1) std::snprintf(buf, sizeof buf, ",%.9g,%.6g,%.6g", row.mean[k], row.sd[k], row.se[k]);
        else std::snprintf(buf, sizeof buf, ",%.9g,,", row.mean[k]);  // one realization: no spread
        f << buf;
      }
      f << "\n";
    }
    if (!f) throw common::InputError(tmp.string() + ": cannot write the file");
  }
  fs::rename(tmp, path);
}

// --- campaign.h5 ---

void text_attribute(H5::H5Object& obj, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value);
}

void integer_attribute(H5::H5Object& obj, const std::string& name, long long value) {
  H5::Attribute a = obj.createAttribute(name, H5::PredType::NATIVE_LLONG, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_LLONG, &value);
}

void number_dataset(H5::Group& g, const std::string& name, const std::vector<double>& v) {
  const hsize_t n = v.size();
  H5::DataSet d = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n));
  if (n > 0) d.write(v.data(), H5::PredType::NATIVE_DOUBLE);
}

void text_dataset(H5::Group& g, const std::string& name, const std::vector<std::string>& v) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  const hsize_t n = v.size();
  H5::DataSet d = g.createDataSet(name, type, H5::DataSpace(1, &n));
  std::vector<const char*> p;
  for (const auto& s : v) p.push_back(s.c_str());
  if (n > 0) d.write(p.data(), type);
}

// The axes: each one's key and values, and a cases axis's overrides.
void write_axes(H5::Group axes, const protocols::Sweep& w) {
  for (std::size_t a = 0; a < w.axes.size(); ++a) {
    H5::Group g = axes.createGroup(std::to_string(a));
    text_attribute(g, "key", w.axes[a].key);
    text_dataset(g, "values", w.axes[a].values);
    if (!w.axes[a].is_cases()) continue;
    std::vector<std::string> sets;
    for (const auto& c : w.axes[a].cases) {
      std::string t;
      for (const auto& o : c) {
        if (!t.empty()) t += "; ";
        t += o;
      }
      sets.push_back(t);
    }
    text_dataset(g, "overrides", sets);
  }
}

// Each point's values and its finished realizations' steps.csv columns.
void write_points(H5::Group points, const protocols::Sweep& w, const std::vector<JobSteps>& jobs) {
  for (int p = 0; p < w.points(); ++p) {
    char name[16];
    std::snprintf(name, sizeof name, "p%02d", p + 1);
    H5::Group g = points.createGroup(name);
    const auto v = w.point_values(p);
    for (std::size_t a = 0; a < v.size(); ++a) text_attribute(g, w.axes[a].key, v[a]);
    for (const auto& s : jobs) {
      if (s.job.point != p) continue;
      char rname[16];
      std::snprintf(rname, sizeof rname, "r%d", s.job.realization);
      H5::Group r = g.createGroup(rname);
      integer_attribute(r, "seed", s.job.seed);
      for (std::size_t c = 0; c < s.columns.size(); ++c) number_dataset(r, s.columns[c], s.values[c]);
    }
  }
}

// summary.csv's table, a dataset per column.
void write_summary(H5::Group summary, const protocols::Sweep& w, const std::vector<SummaryRow>& rows) {
  std::vector<double> point, step, n;
  for (const auto& row : rows) {
    point.push_back(row.point + 1);
    step.push_back(row.step);
    n.push_back(row.realizations);
  }
  number_dataset(summary, "point", point);
  for (std::size_t a = 0; a < w.axes.size(); ++a) {
    std::vector<std::string> v;
    for (const auto& row : rows) v.push_back(w.point_values(row.point)[a]);
    text_dataset(summary, w.axes[a].key, v);
  }
  number_dataset(summary, "step", step);
  number_dataset(summary, "realizations", n);
  for (int k = 0; k < kQuantityCount; ++k) {
    std::vector<double> mean, sd, se;
    for (const auto& row : rows) {
      mean.push_back(row.mean[k]);
      sd.push_back(row.sd[k]);
      se.push_back(row.se[k]);
    }
    number_dataset(summary, std::string(kQuantities[k]) + "_mean", mean);
    number_dataset(summary, std::string(kQuantities[k]) + "_sd", sd);
    number_dataset(summary, std::string(kQuantities[k]) + "_se", se);
  }
}

void write_campaign_h5(const protocols::Sweep& w, const std::vector<JobSteps>& jobs, const std::vector<SummaryRow>& rows,
                       const fs::path& path) {
  const fs::path tmp = path.string() + ".part";
  H5::Exception::dontPrint();
  try {
    H5::H5File file(tmp.string(), H5F_ACC_TRUNC);
    H5::Group sweep = file.createGroup("sweep");
    text_attribute(sweep, "file", w.file);
    text_attribute(sweep, "experiment", w.experiment_file.empty() ? "(the embedded default)" : w.experiment_file);
    text_attribute(sweep, "combine", w.zip ? "zip" : "grid");
    integer_attribute(sweep, "realizations", w.realizations);
    integer_attribute(sweep, "seed", w.seed);
    text_dataset(sweep, "text", {common::read_text_file(w.file)});
    write_axes(file.createGroup("axes"), w);
    write_points(file.createGroup("points"), w, jobs);
    write_summary(file.createGroup("summary"), w, rows);
  } catch (const H5::Exception& e) {
    throw common::InputError(tmp.string() + ": cannot write the HDF5 file (" + e.getDetailMsg() + ")");
  }
  fs::rename(tmp, path);
}

}  // namespace

void write_points_csv(const protocols::Sweep& w, const std::string& out_dir) {
  const fs::path path = fs::path(out_dir) / "points.csv";
  std::ofstream f(path);
  f << "point";
  for (const auto& a : w.axes) f << "," << csv_field(a.key);
  f << "\n";
  for (int p = 0; p < w.points(); ++p) {
    f << p + 1;
    for (const auto& v : w.point_values(p)) f << "," << csv_field(v);
    f << "\n";
  }
  if (!f) throw common::InputError(path.string() + ": cannot write the file");
}

int write_campaign_outputs(const protocols::Sweep& w, const std::string& out_dir, bool figures) {
  const fs::path out(out_dir);
  const auto jobs = read_finished_jobs(w, out);
  const auto rows = summarise(jobs);
  write_summary_csv(w, rows, out / "summary.csv");
  write_campaign_h5(w, jobs, rows, out / "campaign.h5");
  if (figures && !jobs.empty()) {
    draw_figures("scripts/plot_sweep.py", out_dir, true);
  }
  return static_cast<int>(jobs.size());
}

}  // namespace rig_app
