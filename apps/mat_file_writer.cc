#include "mat_file_writer.h"

#include <cctype>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <utility>

#include <matio.h>

#include "atomic_file.h"
#include "csv_line.h"

namespace hytrack::app {
namespace {

// One column of a CSV: numbers when every cell is one (an empty cell is NaN) and one is not
// empty, else text.
struct Column {
  std::string name;
  std::vector<double> numbers;
  std::vector<std::string> text;
  bool numeric = true;
};

bool ParseNumber(const std::string& cell, double* value) {
  if (cell.empty()) {
    *value = std::nan("");
    return true;
  }
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() + cell.size();
}

std::vector<Column> ReadCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string() + " for results.mat");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path.string() + " has no header");
  std::vector<Column> columns;
  for (const std::string& name : SplitCsvLine(line)) columns.push_back({name, {}, {}, true});
  // A sliding row's mode reads "m|n" (the modes on both sides): mode m, sliding_mode n.
  const std::size_t mode_at = [&] {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i].name == "mode") return i;
    }
    return columns.size();
  }();
  Column sliding{"sliding_mode", {}, {}, true};
  long row = 1;
  while (std::getline(in, line)) {
    ++row;
    std::vector<std::string> cells = SplitCsvLine(line);
    if (cells.size() != columns.size()) {
      throw std::runtime_error(path.string() + ":" + std::to_string(row) + ": " + std::to_string(cells.size()) +
                               " cells, the header has " + std::to_string(columns.size()));
    }
    if (mode_at < columns.size()) {
      const std::size_t bar = cells[mode_at].find('|');
      sliding.numbers.push_back(bar == std::string::npos ? -1.0 : std::atof(cells[mode_at].c_str() + bar + 1));
      if (bar != std::string::npos) cells[mode_at].resize(bar);
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      double v = 0.0;
      columns[i].text.push_back(cells[i]);
      if (columns[i].numeric && ParseNumber(cells[i], &v)) {
        columns[i].numbers.push_back(v);
      } else {
        columns[i].numeric = false;
      }
    }
  }
  // A column of empty cells only (a sweep's messages when every run went well) is text.
  for (Column& c : columns) {
    if (c.numeric && std::all_of(c.text.begin(), c.text.end(), [](const std::string& t) { return t.empty(); })) c.numeric = false;
  }
  if (mode_at < columns.size()) columns.insert(columns.begin() + static_cast<long>(mode_at) + 1, sliding);
  return columns;
}

struct MatVarDeleter {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatVar = std::unique_ptr<matvar_t, MatVarDeleter>;

MatVar Doubles(const std::vector<double>& v) {
  std::size_t dims[2] = {v.size(), 1};
  return MatVar(Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                              const_cast<double*>(v.data()), 0));
}

MatVar Chars(const std::string& s) {
  std::size_t dims[2] = {1, s.size()};
  return MatVar(Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char*>(s.data()), 0));
}

MatVar Strings(const std::vector<std::string>& v) {
  std::size_t dims[2] = {v.size(), 1};
  MatVar cell(Mat_VarCreate(nullptr, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0));
  for (std::size_t i = 0; i < v.size(); ++i) Mat_VarSetCell(cell.get(), static_cast<int>(i), Chars(v[i]).release());
  return cell;
}

// A 1×1 struct with one field per column, plus `extra` fields.
MatVar Struct(const char* name, const std::vector<Column>& columns, std::vector<std::pair<std::string, MatVar>> extra) {
  std::vector<const char*> fields;
  for (const Column& c : columns) fields.push_back(c.name.c_str());
  for (const auto& [field, var] : extra) fields.push_back(field.c_str());
  std::size_t dims[2] = {1, 1};
  MatVar s(Mat_VarCreateStruct(name, 2, dims, fields.data(), static_cast<unsigned>(fields.size())));
  if (!s) throw std::runtime_error("matio: cannot create the struct " + std::string(name ? name : "events"));
  for (const Column& c : columns) {
    Mat_VarSetStructFieldByName(s.get(), c.name.c_str(), 0, (c.numeric ? Doubles(c.numbers) : Strings(c.text)).release());
  }
  for (auto& [field, var] : extra) Mat_VarSetStructFieldByName(s.get(), field.c_str(), 0, var.release());
  return s;
}

}  // namespace

std::string MatFileWriter::VariableName(const std::string& law) {
  std::string name = law;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
  }
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0]))) name = "law_" + name;
  return name;
}

void MatFileWriter::WriteSweep(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "sweep.mat";
  std::vector<Column> columns = ReadCsv(dir / "sweep.csv");
  for (Column& c : columns) c.name = VariableName(c.name);
  const std::filesystem::path temporary = TemporaryPathFor(path);
  mat_t* mat = Mat_CreateVer(temporary.c_str(), nullptr, MAT_FT_MAT5);
  if (mat == nullptr) throw std::runtime_error("cannot create " + path.string());
  MatVar sweep = Struct("sweep", columns, {});
  bool ok = Mat_VarWrite(mat, sweep.get(), MAT_COMPRESSION_ZLIB) == 0;
  ok = Mat_Close(mat) == 0 && ok;
  if (!ok) {
    std::filesystem::remove(temporary);
    throw std::runtime_error("cannot write " + path.string());
  }
  CommitTemporary(path);
}

void MatFileWriter::Write(const std::string& summary_json) const {
  const std::filesystem::path path = dir_ / "results.mat";
  const std::filesystem::path temporary = TemporaryPathFor(path);
  mat_t* mat = Mat_CreateVer(temporary.c_str(), nullptr, MAT_FT_MAT5);
  if (mat == nullptr) throw std::runtime_error("cannot create " + path.string());
  bool ok = true;
  for (const std::string& law : laws_) {
    std::vector<std::pair<std::string, MatVar>> extra;
    extra.emplace_back("events", Struct(nullptr, ReadCsv(dir_ / (law + ".events.csv")), {}));
    const std::string name = VariableName(law);
    MatVar arc = Struct(name.c_str(), ReadCsv(dir_ / (law + ".csv")), std::move(extra));
    ok = ok && Mat_VarWrite(mat, arc.get(), MAT_COMPRESSION_ZLIB) == 0;
  }
  std::size_t dims[2] = {1, summary_json.size()};
  MatVar text(Mat_VarCreate("summary_json", MAT_C_CHAR, MAT_T_UINT8, 2, dims,
                            const_cast<char*>(summary_json.data()), 0));
  ok = ok && Mat_VarWrite(mat, text.get(), MAT_COMPRESSION_ZLIB) == 0;
  ok = Mat_Close(mat) == 0 && ok;
  if (!ok) {
    std::filesystem::remove(temporary);
    throw std::runtime_error("cannot write " + path.string());
  }
  CommitTemporary(path);
}

}  // namespace hytrack::app
