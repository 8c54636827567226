#include "rovar/rf/rf_report.hpp"

// Text and CSV forms of the RF report (include/rovar/rf/rf_report.hpp).

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rovar::rf {
namespace {

std::string Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

void AppendCell(std::string* line, const std::string& cell, size_t width, bool left) {
  std::string padded = cell;
  if (padded.size() < width) {
    padded = left ? padded + std::string(width - padded.size(), ' ')
                  : std::string(width - padded.size(), ' ') + padded;
  }
  *line += padded + "  ";
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string CsvNumber(double v) { return std::isfinite(v) ? Fixed(v, 4) : ""; }

}  // namespace

std::string FormatRfReport(const RfReport& report) {
  std::vector<std::string> tables;
  for (const RfReportRow& row : report.rows) {
    if (std::find(tables.begin(), tables.end(), row.table) == tables.end()) {
      tables.push_back(row.table);
    }
  }
  std::string out;
  for (const std::string& table : tables) {
    std::vector<const RfReportRow*> rows;
    for (const RfReportRow& row : report.rows) {
      if (row.table == table) rows.push_back(&row);
    }
    bool any_bias = false, any_target = false, any_accuracy = false;
    size_t w_case = 4, w_method = 6;
    for (const RfReportRow* row : rows) {
      any_bias |= std::isfinite(row->bias_m);
      any_target |= std::isfinite(row->target_median_m);
      any_accuracy |=
          std::isfinite(row->subset_accuracy) || std::isfinite(row->per_anchor_accuracy);
      w_case = std::max(w_case, row->case_name.size());
      w_method = std::max(w_method, row->method.size());
    }
    std::string header;
    AppendCell(&header, "case", w_case, true);
    AppendCell(&header, "method", w_method, true);
    AppendCell(&header, "n", 6, false);
    if (any_accuracy) {
      AppendCell(&header, "subset", 6, false);
      AppendCell(&header, "anchor", 6, false);
    }
    AppendCell(&header, "median", 6, false);
    AppendCell(&header, "p90", 6, false);
    if (any_target) AppendCell(&header, "paper", 6, false);
    if (any_bias) AppendCell(&header, "bias", 6, false);
    header += "note";
    out += "== " + table + "\n" + header + "\n";
    for (const RfReportRow* row : rows) {
      std::string line;
      AppendCell(&line, row->case_name, w_case, true);
      AppendCell(&line, row->method, w_method, true);
      AppendCell(&line, std::to_string(row->n), 6, false);
      if (any_accuracy) {
        AppendCell(&line, Fixed(row->subset_accuracy, 3), 6, false);
        AppendCell(&line, Fixed(row->per_anchor_accuracy, 3), 6, false);
      }
      AppendCell(&line, Fixed(row->median_m, 3), 6, false);
      AppendCell(&line, Fixed(row->p90_m, 3), 6, false);
      if (any_target) AppendCell(&line, Fixed(row->target_median_m, 2), 6, false);
      if (any_bias) AppendCell(&line, Fixed(row->bias_m, 3), 6, false);
      line += row->note;
      while (!line.empty() && line.back() == ' ') line.pop_back();
      out += line + "\n";
    }
    out += "\n";
  }
  out +=
      "units: median, p90, paper, bias in metres; subset / anchor = selection accuracy "
      "(exact K-subset, per heard anchor)\n";
  for (const std::string& note : report.notes) out += "- " + note + "\n";
  return out;
}

std::string FormatRfReportCsv(const RfReport& report) {
  std::string out =
      "table,case,method,n,median_m,p90_m,bias_m,target_median_m,subset_accuracy,"
      "per_anchor_accuracy,note\n";
  for (const RfReportRow& r : report.rows) {
    out += CsvField(r.table) + "," + CsvField(r.case_name) + "," + CsvField(r.method) + "," +
           std::to_string(r.n) + "," + CsvNumber(r.median_m) + "," + CsvNumber(r.p90_m) + "," +
           CsvNumber(r.bias_m) + "," + CsvNumber(r.target_median_m) + "," +
           CsvNumber(r.subset_accuracy) + "," + CsvNumber(r.per_anchor_accuracy) + "," +
           CsvField(r.note) + "\n";
  }
  return out;
}

}  // namespace rovar::rf
