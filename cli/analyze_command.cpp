#include <cmath>
#include <complex>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "controllers/sliding_analysis.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "output/atomic_file.hpp"
#include "scenarios/reader/scenario.hpp"

namespace cranebench {
namespace {

using OrderedJson = nlohmann::ordered_json;

// The parent of a written gain set: the paper's gains under the reading where all three laws run.
constexpr const char* kPlacedParent = "paper-saturated";

struct AnalyzeOptions {
  std::string gains = "paper";
  std::vector<double> rope_lengths_m = {0.32, 0.2};  // nominal, and c2-uncertainty's true length
  std::string place;
  std::string write_gains;
  bool json = false;
};

std::string Printf(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string Short(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return Printf("%.6g", value);
}

std::string PoleText(const std::complex<double>& p) {
  if (p.imag() == 0.0) return Short(p.real());
  return Short(p.real()) + (p.imag() > 0 ? " + " : " - ") + Short(std::abs(p.imag())) + "i";
}

std::string VectorText(const Vec2& v) {
  return "[" + FormatNumber(v[0]) + ", " + FormatNumber(v[1]) + "]";
}

std::string SurfaceText(const SlidingSurface& s) {
  return "lambda1 = " + VectorText(s.lambda1) + "  lambda2 = " + VectorText(s.lambda2) +
         "  lambda3 = " + VectorText(s.lambda3);
}

std::string PolynomialText(const CubicCoefficients& a) {
  std::string out = Short(a[0]) + " s^3";
  const char* powers[] = {" s^2", " s", ""};
  for (int k = 1; k < 4; ++k) {
    out += a[k] < 0 ? " - " : " + ";
    out += Short(std::abs(a[k])) + powers[k - 1];
  }
  return out;
}

// Non-finite numbers have no JSON form: null.
OrderedJson JsonNumber(double value) {
  return std::isfinite(value) ? OrderedJson(value) : OrderedJson(nullptr);
}

OrderedJson SurfaceJson(const SlidingSurface& s) {
  return {{"lambda1", {s.lambda1[0], s.lambda1[1]}},
          {"lambda2", {s.lambda2[0], s.lambda2[1]}},
          {"lambda3", {s.lambda3[0], s.lambda3[1]}}};
}

OrderedJson AnalysisJson(const ChannelAnalysis& a) {
  OrderedJson poles = OrderedJson::array();
  for (int i = 0; i < 3; ++i) {
    poles.push_back({{"re", a.poles[i].real()},
                     {"im", a.poles[i].imag()},
                     {"time_constant_s", JsonNumber(a.time_constants_s[i])}});
  }
  return {{"channel", std::string(SwingChannelName(a.channel))},
          {"rope_length_m", a.rope_length_m},
          {"lambda1", a.lambdas.lambda1},
          {"lambda2", a.lambdas.lambda2},
          {"lambda3", a.lambdas.lambda3},
          {"coefficients",
           {a.coefficients[0], a.coefficients[1], a.coefficients[2], a.coefficients[3]}},
          {"poles", poles},
          {"natural_frequency_radps", JsonNumber(a.natural_frequency_radps)},
          {"damping_ratio", JsonNumber(a.damping_ratio)},
          {"slowest_time_constant_s", JsonNumber(a.slowest_time_constant_s)},
          {"hurwitz", a.hurwitz}};
}

void PrintAnalysis(const ChannelAnalysis& a, std::ostream& out) {
  const int index = a.channel == SwingChannel::kXDelta ? 1 : 2;
  char head[256];
  std::snprintf(
      head, sizeof head, "%s  l = %s m  (lambda1%d = %s, lambda2%d = %s, lambda3%d = %s)\n",
      std::string(SwingChannelName(a.channel)).c_str(), Short(a.rope_length_m).c_str(), index,
      FormatNumber(a.lambdas.lambda1).c_str(), index, FormatNumber(a.lambdas.lambda2).c_str(),
      index, FormatNumber(a.lambdas.lambda3).c_str());
  out << head << "    " << PolynomialText(a.coefficients) << " = 0\n";
  char line[128];
  std::snprintf(line, sizeof line, "    %-30s %12s\n", "pole [1/s]", "tau [s]");
  out << line;
  for (int i = 0; i < 3; ++i) {
    std::snprintf(line, sizeof line, "    %-30s %12s\n", PoleText(a.poles[i]).c_str(),
                  Short(a.time_constants_s[i]).c_str());
    out << line;
  }
  out << "    ";
  if (a.has_oscillatory_pair) {
    out << "pair: wn = " << Short(a.natural_frequency_radps)
        << " rad/s, zeta = " << Short(a.damping_ratio) << ";  ";
  } else {
    out << "no oscillatory pair;  ";
  }
  out << "slowest tau = " << Short(a.slowest_time_constant_s)
      << " s;  Hurwitz: " << (a.hurwitz ? "yes" : "NO") << "\n\n";
}

void PrintSummary(const std::vector<ChannelAnalysis>& all, std::ostream& out) {
  char line[160];
  std::snprintf(line, sizeof line, "%-9s %8s %12s %12s %16s %8s\n", "channel", "l [m]",
                "wn [rad/s]", "zeta", "slowest tau [s]", "Hurwitz");
  out << line;
  for (const ChannelAnalysis& a : all) {
    std::snprintf(line, sizeof line, "%-9s %8s %12s %12s %16s %8s\n",
                  std::string(SwingChannelName(a.channel)).c_str(), Short(a.rope_length_m).c_str(),
                  a.has_oscillatory_pair ? Short(a.natural_frequency_radps).c_str() : "-",
                  a.has_oscillatory_pair ? Short(a.damping_ratio).c_str() : "-",
                  Short(a.slowest_time_constant_s).c_str(), a.hurwitz ? "yes" : "NO");
    out << line;
  }
}

// A shell word, quoted only when it needs to be.
std::string ShellWord(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-+=.,/:@%") == std::string::npos) {
    return word;
  }
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The command as given, options in their declaration order (equivalent to what was typed; CLI11
// keeps no raw argv). Recorded in a written gain set's description.
std::string CommandLine(const CLI::App& command) {
  std::string out = "cranebench " + command.get_name();
  for (const CLI::Option* option : command.get_options()) {
    if (option->count() == 0 || option->get_name() == "--help") continue;
    if (option->get_expected_min() == 0) {  // a flag
      out += " " + option->get_name();
      continue;
    }
    for (const std::string& value : option->results()) {
      out += " " + option->get_name() + " " + ShellWord(value);
    }
  }
  return out;
}

std::string PlacedDescription(const PolePlacement& target, double rope_length_m, double g,
                              const std::string& command) {
  const double wn = target.natural_frequency_radps, zeta = target.damping_ratio;
  std::string poles;
  if (zeta < 1.0) {
    poles = Short(-zeta * wn) + " +/- " + Short(wn * std::sqrt(1.0 - zeta * zeta)) + "i";
  } else {
    const double r = wn * std::sqrt(zeta * zeta - 1.0);
    poles = Short(-zeta * wn + r) + ", " + Short(-zeta * wn - r);
  }
  return "Sliding surface (13) placed by `" + command + "`: the sliding dynamics on sigma = 0 " +
         "(linearised, ship still) of both channels have poles " + poles + " and " +
         Short(-target.real_pole_radps) + " 1/s (wn = " + FormatNumber(wn) +
         " rad/s, zeta = " + FormatNumber(zeta) + ", real pole at -" +
         FormatNumber(target.real_pole_radps) + ") for l = " + FormatNumber(rope_length_m) +
         " m, g = " + FormatNumber(g) +
         " m/s^2 (docs/design.md#controllers). Every other gain from " + kPlacedParent +
         " (50 N limit, K* >= 0).";
}

// --write-gains: the placed surface as a gain set extending kPlacedParent, checked as the loader
// will check it (condition (14)) before anything is written, and read back through the loader.
void WritePlacedGainSet(const AnalyzeOptions& o, const PolePlacement& target,
                        const SlidingSurface& surface, double g, const std::string& command,
                        OrderedJson& report, std::ostringstream& text) {
  GainSet parent = LoadGainSet(kPlacedParent);
  parent.gains.surface = surface;
  try {
    parent.gains.Validate();
  } catch (const ParameterError& e) {
    throw InputError("--place", "",
                     "the placed surface is not a valid gain set: " + std::string(e.what()));
  }
  OrderedJson file;
  file["extends"] = kPlacedParent;
  file["description"] = PlacedDescription(target, o.rope_lengths_m.front(), g, command);
  const OrderedJson lambdas = SurfaceJson(surface);
  for (const auto& [key, value] : lambdas.items()) file[key] = value;
  WriteFileAtomically(o.write_gains, file.dump(2) + "\n");
  const GainSet written = LoadGainSet(o.write_gains);  // round trip through the real loader
  report["wrote"] = written.file;
  text << "\nwrote gain set '" << written.name << "' to " << written.file << " (extends "
       << kPlacedParent << ")\n";
}

int RunAnalyze(const AnalyzeOptions& o, const std::string& command) {
  const double g = CraneParameters{}.gravity_mps2;
  for (double l : o.rope_lengths_m) {
    if (!std::isfinite(l) || !(l > 0.0)) {
      throw InputError("--rope-length", "", "must be > 0, got " + FormatNumber(l));
    }
  }

  SlidingSurface surface;
  std::string source_file;  // for error pointers into a gain set
  OrderedJson report;
  report["gravity_mps2"] = g;
  std::ostringstream text;
  text << "Sliding dynamics on sigma = 0 (13), linearised about the hanging equilibrium (ship "
          "still,\nconstant target; docs/design.md#controllers), g = "
       << FormatNumber(g)
       << " m/s^2:\n"
          "  x-delta: (l + lambda21) s^3 + (l lambda11 + lambda31) s^2 + g s + g lambda11 = 0\n"
          "  y-theta: (l - lambda22) s^3 + (l lambda12 - lambda32) s^2 + g s + g lambda12 = 0\n\n";

  std::optional<PolePlacement> target;
  if (!o.place.empty()) {
    try {
      target = ParsePolePlacement(o.place);
    } catch (const ParameterError& e) {
      throw InputError("--place", "", e.what());
    }
    const double design_length = o.rope_lengths_m.front();
    surface = PlaceSlidingPoles(*target, design_length, g);
    report["gain_set"] = nullptr;
    report["placement"] = {{"wn_radps", target->natural_frequency_radps},
                           {"zeta", target->damping_ratio},
                           {"pole_radps", target->real_pole_radps},
                           {"rope_length_m", design_length}};
    text << "placed for l = " << FormatNumber(design_length)
         << " m (the first --rope-length): wn = " << FormatNumber(target->natural_frequency_radps)
         << " rad/s, zeta = " << FormatNumber(target->damping_ratio) << ", real pole at -"
         << FormatNumber(target->real_pole_radps) << " 1/s\n  " << SurfaceText(surface) << "\n\n";
  } else {
    const GainSet set = LoadGainSet(o.gains);
    surface = set.gains.surface;
    source_file = set.file;
    report["gain_set"] = {{"name", set.name}, {"file", set.file}};
    report["placement"] = nullptr;
    text << "gain set '" << set.name << "' (" << set.file << ")\n  " << SurfaceText(surface)
         << "\n\n";
  }
  report["surface"] = SurfaceJson(surface);

  std::vector<ChannelAnalysis> all;
  for (SwingChannel channel : {SwingChannel::kXDelta, SwingChannel::kYTheta}) {
    for (double l : o.rope_lengths_m) {
      try {
        all.push_back(AnalyzeChannel(surface, channel, l, g));
      } catch (const ParameterError& e) {
        if (source_file.empty()) throw InputError("--place", "", e.what());
        throw InputError(source_file, "/" + e.field(), e.reason());
      }
      PrintAnalysis(all.back(), text);
    }
  }
  PrintSummary(all, text);
  OrderedJson channels = OrderedJson::array();
  for (const ChannelAnalysis& a : all) channels.push_back(AnalysisJson(a));
  report["channels"] = channels;

  if (!o.write_gains.empty()) WritePlacedGainSet(o, *target, surface, g, command, report, text);

  if (o.json) {
    std::cout << report.dump(2) << "\n";
  } else {
    std::cout << text.str();
  }
  return kExitOk;
}

}  // namespace

Command AddAnalyzeCommand(CLI::App& app) {
  auto options = std::make_shared<AnalyzeOptions>();
  CLI::App* command = app.add_subcommand(
      "analyze",
      "Sliding dynamics on sigma = 0 of a gain set (poles, damping, time constants per channel "
      "and rope length), or the lambdas that place them (--place)");
  CLI::Option* gains =
      command->add_option("--gains", options->gains, GainsHelp())->capture_default_str();
  command
      ->add_option("--rope-length", options->rope_lengths_m,
                   "Rope length(s) to analyse at [m], repeatable (default: 0.32 the nominal, 0.2 "
                   "the true length of c2-uncertainty). --place designs for the first one")
      ->capture_default_str();
  CLI::Option* place = command->add_option(
      "--place", options->place,
      "Solve for lambda1, lambda2, lambda3 of both channels so that the sliding dynamics have "
      "poles -zeta wn +/- i wn sqrt(1 - zeta^2) and -pole: \"wn=4,zeta=0.5,pole=2\"");
  place->excludes(gains);
  command
      ->add_option("--write-gains", options->write_gains,
                   std::string("Write the placed lambdas as a gain set (extends ") + kPlacedParent +
                       ") to this JSON file")
      ->needs(place);
  command->add_flag("--json", options->json, "Machine-readable output on stdout");

  command->footer(
      "Examples:\n"
      "  cranebench analyze --gains retuned\n"
      "  cranebench analyze --gains paper --rope-length 0.32 --rope-length 0.2 --json\n"
      "  cranebench analyze --place wn=4,zeta=0.7,pole=3 --write-gains my-gains.json");
  return {command, [command, options](const CommandContext&) {
            return RunAnalyze(*options, CommandLine(*command));
          }};
}

}  // namespace cranebench
