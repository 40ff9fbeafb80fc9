#include "io/gnuplot.hpp"

#include "io/atomic_file.hpp"
#include "io/error.hpp"

#include <cstdlib>
#include <fstream>

namespace sharc::io {

bool gnuplot_available() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

void plot_png(const std::filesystem::path& png, const std::string& script) {
  std::filesystem::path tmp_png = png;
  tmp_png += ".tmp.png";
  std::string s = script;
  const std::string quoted = "'" + tmp_png.string() + "'";
  for (std::size_t p = s.find("OUTPUT"); p != std::string::npos; p = s.find("OUTPUT", p + quoted.size()))
    s.replace(p, 6, quoted);
  std::filesystem::path gp = png;
  gp += ".gp";
  write_file_atomically(gp, s);
  const std::string cmd = "gnuplot '" + gp.string() + "' > '" + gp.string() + ".log' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  if (rc != 0 || !std::filesystem::exists(tmp_png)) {
    std::filesystem::remove(tmp_png, ec);
    throw InputError(gp.string(), 0, 0, "gnuplot failed (see " + gp.string() + ".log)");
  }
  std::filesystem::rename(tmp_png, png, ec);
  if (ec) throw InputError(png.string(), 0, 0, "cannot rename into place: " + ec.message());
  std::filesystem::remove(gp.string() + ".log", ec);
}

}  // namespace sharc::io
