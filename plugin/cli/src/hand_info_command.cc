// bigrasp hand-info URDF [--package-path NAME=DIR] [--inertia-density D] [--fit-fingertips]
// [--json]: what bigrasp reads from a hand's URDF (fingers, joints with limits and effort, link
// masses, total mass) and what it lacks for a grasp.
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "bigrasp/physics/fingertip_fit.h"
#include "bigrasp/physics/urdf_loader.h"
#include "bigrasp/plugin/hand_info.h"
#include "commands.h"

namespace bigrasp::cli {
namespace {

struct HandInfoArgs {
  std::string urdf;
  std::vector<std::string> package_paths;  // NAME=DIR
  CLI::Option* density_option = nullptr;
  double density_kg_m3 = 0.0;
  CLI::Option* mass_option = nullptr;
  double mass_kg = 0.0;
  CLI::Option* effort_option = nullptr;
  double effort_limit_nm = 0.0;
  std::vector<std::string> fingertips;  // FINGER=LINK:RADIUS
  bool fit_fingertips = false;
  bool json = false;
};

// Density used only to load a URDF whose links lack <inertial> when none was given, so that its
// fingers and joints can still be listed; the masses it gives are not reported.
constexpr double kListingOnlyDensity = 1000.0;

bool Given(const CLI::Option* option) { return option != nullptr && option->count() > 0; }

// Fills `options` from the flags; on a bad flag writes the message and returns false.
bool ReadOptions(const HandInfoArgs& args, physics::UrdfLoadOptions* options, std::string* why) {
  for (const std::string& entry : args.package_paths) {
    const std::size_t eq = entry.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == entry.size()) {
      *why = "--package-path: expected NAME=DIR, got '" + entry + "'";
      return false;
    }
    options->package_paths[entry.substr(0, eq)] = entry.substr(eq + 1);
  }
  if (Given(args.density_option)) {
    if (!(std::isfinite(args.density_kg_m3) && args.density_kg_m3 > 0.0)) {
      *why = "--inertia-density: must be > 0 (kg/m^3)";
      return false;
    }
    options->derive_inertia_density_kg_m3 = args.density_kg_m3;
  }
  if (Given(args.mass_option)) {
    if (!(std::isfinite(args.mass_kg) && args.mass_kg > 0.0)) {
      *why = "--mass: must be > 0 (kg)";
      return false;
    }
    if (options->derive_inertia_density_kg_m3) {
      *why = "--mass: give --inertia-density or --mass, not both";
      return false;
    }
    options->derive_total_mass_kg = args.mass_kg;
  }
  if (Given(args.effort_option)) {
    if (!(std::isfinite(args.effort_limit_nm) && args.effort_limit_nm > 0.0)) {
      *why = "--effort-limit: must be > 0 (N m)";
      return false;
    }
    options->default_effort_limit = args.effort_limit_nm;
  }
  for (const std::string& entry : args.fingertips) {
    const std::size_t eq = entry.find('=');
    const std::size_t colon = entry.rfind(':');
    physics::FingertipOverride tip;
    if (eq != std::string::npos && colon != std::string::npos && colon > eq + 1 && eq > 0) {
      tip.finger = entry.substr(0, eq);
      tip.link = entry.substr(eq + 1, colon - eq - 1);
      try {
        std::size_t used = 0;
        tip.radius_m = std::stod(entry.substr(colon + 1), &used);
        if (used != entry.size() - colon - 1) tip.radius_m = 0.0;
      } catch (const std::exception&) {
        tip.radius_m = 0.0;
      }
    }
    if (tip.finger.empty() || tip.link.empty() || !(tip.radius_m > 0.0)) {
      *why = "--fingertip: expected FINGER=LINK:RADIUS_M with RADIUS_M > 0, got '" + entry + "'";
      return false;
    }
    options->fingertips.push_back(tip);
  }
  return options->IsValid(why);
}

int RunHandInfo(const HandInfoArgs& args) {
  physics::UrdfLoadOptions options;
  std::string why;
  if (!ReadOptions(args, &options, &why)) {
    std::cerr << "bigrasp hand-info: " << why << "\n";
    return kBadInput;
  }
  if (args.fit_fingertips) {
    if (!options.fingertips.empty()) {
      std::cerr << "bigrasp hand-info: --fit-fingertips: give it or --fingertip, not both\n";
      return kBadInput;
    }
    try {
      for (const physics::FittedFingertip& fit :
           physics::FitFingertipPads(args.urdf, options.package_paths)) {
        options.fingertips.push_back({fit.link, fit.link, fit.pad.radius_m, fit.pad.p_LS});
      }
    } catch (const std::exception& e) {
      std::cerr << "bigrasp hand-info: --fit-fingertips: " << e.what() << "\n";
      return kBadInput;
    }
  }
  plugin::HandInfo info;
  std::vector<std::string> unsupplied;
  try {
    bool masses_missing = false;
    for (const physics::UrdfGap& gap : physics::FindUrdfGaps(args.urdf, options)) {
      if (gap.supplied) continue;
      if (gap.kind == "inertial") masses_missing = true;
      if (gap.kind != "effort") unsupplied.push_back(gap.message);
    }
    physics::UrdfLoadOptions load = options;
    if (masses_missing) load.derive_inertia_density_kg_m3 = kListingOnlyDensity;
    const std::unique_ptr<physics::ArticulatedBody> body = physics::LoadUrdf(args.urdf, load);
    info = plugin::DescribeLoadedHand(*body);
    if (masses_missing) {
      // The stand-in density gave these masses: they are not the hand's.
      for (plugin::HandInfo::Link& link : info.links) {
        if (link.mass_source == "urdf") continue;
        link.mass_kg = std::numeric_limits<double>::quiet_NaN();
        link.mass_source = "missing";
      }
      info.total_mass_kg = std::numeric_limits<double>::quiet_NaN();
      info.mass_source = "missing";
      info.density_kg_m3.reset();
    }
  } catch (const std::exception& e) {
    std::cerr << "bigrasp hand-info: " << e.what() << "\n";
    return kBadInput;
  }
  if (args.fit_fingertips) {
    for (plugin::HandInfo::Finger& f : info.fingers) f.source = "fit_fingertips";
  }
  info.missing.insert(info.missing.begin(), unsupplied.begin(), unsupplied.end());
  std::cout << (args.json ? plugin::HandInfoJson(info) + "\n" : plugin::HandInfoText(info));
  std::cout.flush();
  if (!info.missing.empty()) {
    std::cerr << "bigrasp hand-info: " << info.missing.front();
    if (info.missing.size() > 1) std::cerr << " (and " << info.missing.size() - 1 << " more)";
    std::cerr << "\n";
    return kBadInput;
  }
  return std::cout ? kOk : kBadInput;
}

}  // namespace

void RegisterHandInfo(CLI::App& app, Registry& registry) {
  auto args = std::make_shared<HandInfoArgs>();
  CLI::App* sub = app.add_subcommand(
      "hand-info",
      "Show what bigrasp reads from a hand's URDF: its fingers (tip link and radius, the joints\n"
      "that move them), its movable joints (limits, effort), the link masses and the total\n"
      "mass, and what the URDF lacks for a grasp (no <inertial>, effort 0 on a finger joint,\n"
      "no fingertip). The flags supply what is missing, as the scenario keys of a hand do.");
  sub->add_option("urdf", args->urdf, "URDF file")->required();
  sub->add_option("--package-path", args->package_paths,
                  "NAME=DIR: resolve package://NAME/... meshes in DIR (repeatable)");
  args->density_option = sub->add_option(
      "--inertia-density", args->density_kg_m3,
      "kg/m^3: mass and inertia of links without <inertial> from their collision geometry "
      "(scenario key inertia_density_kg_m3)");
  args->mass_option = sub->add_option(
      "--mass", args->mass_kg,
      "kg: total hand mass, spread over links without <inertial> by collision volume "
      "(scenario key mass_kg)");
  args->effort_option =
      sub->add_option("--effort-limit", args->effort_limit_nm,
                      "N m: effort limit of every movable joint whose URDF effort is 0 or missing "
                      "(scenario key effort_limits_nm)");
  sub->add_option("--fingertip", args->fingertips,
                  "FINGER=LINK:RADIUS_M: name a fingertip explicitly (repeatable; scenario key "
                  "fingertips)");
  sub->add_flag("--fit-fingertips", args->fit_fingertips,
                "Fit a sphere to the pad of each mesh fingertip (the distal end of its collision "
                "mesh) and list the fingers with it (scenario value fingertips: auto)");
  sub->add_flag("--json", args->json, "Write JSON instead of text");
  sub->footer(
      "Examples:\n"
      "  bigrasp hand-info assets/hands/right_hand.urdf\n"
      "  bigrasp hand-info assets/hands/left_hand.urdf --json\n"
      "  bigrasp hand-info my_description/urdf/hand.urdf --package-path "
      "my_description=my_description \\\n"
      "      --inertia-density 1100 --effort-limit 0.7 --fingertip index=link_3.0_tip:0.012\n"
      "  bigrasp hand-info leap_description/robot.urdf --fit-fingertips --json\n"
      "      (each mesh fingertip's fitted sphere: fingers[].link, tip_radius_m, center_m)\n"
      "Exit codes: 0 the hand can be used, 2 it cannot (the listing is still printed; the\n"
      "first missing field on stderr, one line naming the file and the link or joint) or bad\n"
      "input.");
  registry.Add(sub, [args] { return RunHandInfo(*args); });
}

}  // namespace bigrasp::cli
