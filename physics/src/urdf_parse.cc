#include "bigrasp/physics/internal/urdf_parse.h"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <mutex>
#include <vector>

#include "bigrasp/physics/urdf_loader.h"

namespace bigrasp::physics::internal {
namespace {

// Collects what urdfdom reports through console_bridge while parsing. Warnings and errors are
// held back: when the model is null they become the one-line UrdfError (printing them too would
// give a multi-line message on stderr); when it parses, Replay() prints them as usual. Lower
// levels are forwarded at once.
class CapturingOutputHandler : public console_bridge::OutputHandler {
 public:
  explicit CapturingOutputHandler(console_bridge::OutputHandler* forward) : forward_(forward) {}
  void log(const std::string& text, console_bridge::LogLevel level, const char* filename,
           int line) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages_.empty()) messages_ += "; ";
      messages_ += text;
      held_.push_back({text, level, filename ? filename : "", line});
    } else if (forward_) {
      forward_->log(text, level, filename, line);
    }
  }
  const std::string& messages() const { return messages_; }
  void Replay() const {
    if (!forward_) return;
    for (const Held& h : held_) forward_->log(h.text, h.level, h.filename.c_str(), h.line);
  }

 private:
  struct Held {
    std::string text;
    console_bridge::LogLevel level;
    std::string filename;
    int line;
  };
  console_bridge::OutputHandler* forward_;
  std::string messages_;
  std::vector<Held> held_;
};

std::mutex& ConsoleMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

urdf::ModelInterfaceSharedPtr ParseUrdfOrThrow(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UrdfError(path + ": cannot open URDF file");
  std::lock_guard<std::mutex> lock(ConsoleMutex());
  CapturingOutputHandler capture(console_bridge::getOutputHandler());
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDFFile(path);
  } catch (const std::exception& e) {
    console_bridge::restorePreviousOutputHandler();
    throw UrdfError(path + ": malformed URDF: " + e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw UrdfError(path + ": malformed URDF (urdfdom could not parse it)" +
                    (capture.messages().empty() ? std::string() : ": " + capture.messages()));
  }
  capture.Replay();
  return model;
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return X;
}

std::map<std::string, int> JointFileOrder(const std::string& path) {
  std::map<std::string, int> order;
  TiXmlDocument doc;
  if (!doc.LoadFile(path.c_str())) return order;
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) return order;
  int k = 0;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    if (const char* name = j->Attribute("name")) order.emplace(name, k++);
  }
  return order;
}

}  // namespace bigrasp::physics::internal
