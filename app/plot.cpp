#include "plot.h"

#include <cstdlib>
#include <fstream>

namespace agglofit::app {

namespace {

// Single quotes for the shell, so that any directory name survives.
std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string RenderGnuplot(const std::string& dir, const std::string& name, const std::string& script) {
  const std::string path = dir + "/" + name + ".gp";
  {
    std::ofstream out(path);
    if (!out) return "cannot write " + path;
    out << "# " << name << ".png from the CSV files beside this script: gnuplot " << name << ".gp\n"
        << "set terminal pngcairo size 900,600 font 'Sans,11'\nset output '" << name << ".png'\n"
        << "set datafile separator ','\nset key autotitle columnhead\nset grid\n"
        << script;
  }
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    return "gnuplot is not installed (apt-get install gnuplot-nox); run: cd " + dir + " && gnuplot " + name + ".gp";
  const std::string cmd = "cd " + ShellQuote(dir) + " && gnuplot " + ShellQuote(name + ".gp") + " 2>" +
                          ShellQuote(name + ".gnuplot.log");
  if (std::system(cmd.c_str()) != 0) return "gnuplot failed on " + path + " (see " + dir + "/" + name + ".gnuplot.log)";
  std::remove((dir + "/" + name + ".gnuplot.log").c_str());
  return "";
}

}  // namespace agglofit::app
