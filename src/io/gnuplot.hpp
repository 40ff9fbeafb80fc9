#pragma once
//! Figures drawn by gnuplot: a script is written next to its data and run; the PNG appears only if
//! gnuplot succeeded (it draws into a temporary file that is renamed).

#include <filesystem>
#include <string>

namespace sharc::io {

//! True if a `gnuplot` executable is on PATH.
[[nodiscard]] bool gnuplot_available();

//! Runs `script` (gnuplot commands; the placeholder `OUTPUT` is replaced by the quoted PNG path being
//! written) and renames the result to `png`. The script is kept beside it as `<png>.gp` for re-use.
//! Throws InputError on failure.
void plot_png(const std::filesystem::path& png, const std::string& script);

}  // namespace sharc::io
