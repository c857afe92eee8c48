/* The benchmarks' figures as CSV files, for tests/bench/plot-benchmarks and for anyone's
 * spreadsheet: `bench-tracking ... --csv DIR` and `bench-foundation --csv DIR` write
 * DIR/<name>.csv, plot-benchmarks reads them back.
 *
 * The format: lines starting with '#' are comments (where and when it was measured), then a
 * header line with the column names, then one line per row; fields are separated by commas and
 * quoted ("...", with "" for a quote) only when they hold a comma or a quote.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <glib.h>

#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace mocap_bench {

using CsvRow = std::vector<std::string>;

/* A table: its comment lines (without the '#'), its column names and its rows. */
struct CsvTable {
  std::vector<std::string> comments;
  CsvRow columns;
  std::vector<CsvRow> rows;

  /* The index of the column called `name`, or -1. */
  int column (const std::string & name) const
  {
    for (size_t i = 0; i < columns.size (); i++)
      if (columns[i] == name)
        return (int) i;
    return -1;
  }
};

inline std::string
csv_number (double value, int decimals = 3)
{
  char text[64];
  std::snprintf (text, sizeof text, "%.*f", decimals, value);
  return text;
}

/* "2026-12-13", today's date, for the comment lines. */
inline std::string
csv_today ()
{
  char text[32];
  const std::time_t now = std::time (nullptr);
  std::strftime (text, sizeof text, "%Y-%m-%d", std::localtime (&now));
  return text;
}

inline std::string
csv_field (const std::string & value)
{
  if (value.find_first_of (",\"\n") == std::string::npos)
    return value;
  std::string quoted = "\"";
  for (char c : value)
    quoted += c == '"' ? std::string ("\"\"") : std::string (1, c);
  return quoted + "\"";
}

/* Writes `table` to DIR/NAME.csv, creating DIR if needed. Prints the error and returns false
 * when it cannot. */
inline bool
write_csv (const std::string & dir, const std::string & name, const CsvTable & table)
{
  if (g_mkdir_with_parents (dir.c_str (), 0755) != 0) {
    std::fprintf (stderr, "cannot create the directory %s\n", dir.c_str ());
    return false;
  }
  const std::string path = dir + "/" + name + ".csv";
  std::ofstream out (path);
  for (const std::string & c : table.comments)
    out << "# " << c << "\n";
  const auto write_row = [&out] (const CsvRow & row) {
    for (size_t i = 0; i < row.size (); i++)
      out << (i ? "," : "") << csv_field (row[i]);
    out << "\n";
  };
  write_row (table.columns);
  for (const CsvRow & row : table.rows)
    write_row (row);
  out.close ();
  if (!out) {
    std::fprintf (stderr, "cannot write %s\n", path.c_str ());
    return false;
  }
  std::printf ("wrote %s\n", path.c_str ());
  return true;
}

inline CsvRow
csv_split (const std::string & line)
{
  CsvRow fields (1);
  bool quoted = false;
  for (size_t i = 0; i < line.size (); i++) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size () && line[i + 1] == '"')
      fields.back () += '"', i++;
    else if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      fields.emplace_back ();
    else if (c != '\r')
      fields.back () += c;
  }
  return fields;
}

/* Reads `path` into `table`. On failure returns false with the reason in `error`: the file
 * cannot be read, has no header, or a row with another number of fields than the header. */
inline bool
read_csv (const std::string & path, CsvTable & table, std::string & error)
{
  std::ifstream in (path);
  if (!in) {
    error = "cannot read " + path;
    return false;
  }
  table = CsvTable ();
  std::string line;
  int number = 0;
  while (std::getline (in, line)) {
    number++;
    if (line.empty () || line == "\r")
      continue;
    if (line[0] == '#') {
      table.comments.push_back (line.substr (line.rfind ("# ", 0) == 0 ? 2 : 1));
      continue;
    }
    CsvRow row = csv_split (line);
    if (table.columns.empty ()) {
      table.columns = row;
      continue;
    }
    if (row.size () != table.columns.size ()) {
      error = path + ":" + std::to_string (number) + ": " + std::to_string (row.size ()) +
          " fields, the header has " + std::to_string (table.columns.size ());
      return false;
    }
    table.rows.push_back (row);
  }
  if (table.columns.empty ()) {
    error = path + ": no header line";
    return false;
  }
  return true;
}

}  // namespace mocap_bench
