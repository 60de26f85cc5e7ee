// The built-in BVH joint-name maps (declared in retarget.h).

#include <string>
#include <vector>

#include "fitting/animation/retarget.h"

namespace station::animation {
namespace {

using Entries = std::vector<std::pair<std::string, std::string>>;

// Adds the same entries for both sides: `pattern` contains '#' where the side token goes.
void bothSides(Entries& e, const std::string& pattern, const std::string& hanim, const std::string& leftToken,
               const std::string& rightToken) {
  for (int side = 0; side < 2; ++side) {
    std::string name = pattern;
    const auto pos = name.find('#');
    name.replace(pos, 1, side == 0 ? leftToken : rightToken);
    e.emplace_back(name, hanim.empty() ? std::string() : (side == 0 ? "l_" : "r_") + hanim);
  }
}

// Finger joints "<prefix><Finger><n><suffix>" for the H-Anim fingers thumb1-3 and index/middle/ring/pinky
// 1-3.
void fingers(Entries& e, const std::string& leftPrefix, const std::string& rightPrefix,
             const std::string& leftSuffix, const std::string& rightSuffix,
             const std::vector<std::pair<std::string, std::string>>& names, int first, int last) {
  for (const auto& [bvhFinger, hanimFinger] : names) {
    for (int n = first; n <= last; ++n) {
      e.emplace_back(leftPrefix + bvhFinger + std::to_string(n) + leftSuffix,
                     "l_" + hanimFinger + std::to_string(n));
      e.emplace_back(rightPrefix + bvhFinger + std::to_string(n) + rightSuffix,
                     "r_" + hanimFinger + std::to_string(n));
    }
  }
}

NameMap cmuMotionBuilder() {
  NameMap m;
  m.name = "cmu-motionbuilder";
  m.description =
      "CMU cgspeed MotionBuilder-friendly conversion (Hips, LHipJoint, LeftUpLeg, LowerBack, Spine1, Neck1)";
  Entries& e = m.joints;
  e = {{"Hips", "HumanoidRoot"}, {"LowerBack", "vl5"}, {"Spine", "vt10"},    {"Spine1", "vt6"},
       {"Neck", "vc4"},          {"Neck1", "vc2"},     {"Head", "skullbase"}};
  bothSides(e, "#HipJoint", "", "L", "R");
  bothSides(e, "#UpLeg", "hip", "Left", "Right");
  bothSides(e, "#Leg", "knee", "Left", "Right");
  bothSides(e, "#Foot", "ankle", "Left", "Right");
  bothSides(e, "#ToeBase", "midtarsal", "Left", "Right");
  bothSides(e, "#Shoulder", "sternoclavicular", "Left", "Right");
  bothSides(e, "#Arm", "shoulder", "Left", "Right");
  bothSides(e, "#ForeArm", "elbow", "Left", "Right");
  bothSides(e, "#Hand", "wrist", "Left", "Right");
  bothSides(e, "#FingerBase", "", "Left", "Right");
  bothSides(e, "#HandIndex1", "index1", "Left", "Right");
  bothSides(e, "#Thumb", "thumb1", "L", "R");
  return m;
}

NameMap motionBuilder() {
  NameMap m;
  m.name = "motionbuilder";
  m.description =
      "MotionBuilder/Mixamo-style HumanIK names (Hips, Spine, Spine1, Spine2, LeftUpLeg, LeftHandIndex1)";
  Entries& e = m.joints;
  e = {{"Hips", "HumanoidRoot"}, {"Spine", "vl5"}, {"Spine1", "vt10"}, {"Spine2", "vt6"},
       {"Spine3", "vt1"},        {"Neck", "vc4"},  {"Neck1", "vc2"},   {"Head", "skullbase"}};
  bothSides(e, "#UpLeg", "hip", "Left", "Right");
  bothSides(e, "#Leg", "knee", "Left", "Right");
  bothSides(e, "#Foot", "ankle", "Left", "Right");
  bothSides(e, "#ToeBase", "midtarsal", "Left", "Right");
  bothSides(e, "#Shoulder", "sternoclavicular", "Left", "Right");
  bothSides(e, "#Arm", "shoulder", "Left", "Right");
  bothSides(e, "#ForeArm", "elbow", "Left", "Right");
  bothSides(e, "#Hand", "wrist", "Left", "Right");
  fingers(
      e, "LeftHand", "RightHand", "", "",
      {{"Thumb", "thumb"}, {"Index", "index"}, {"Middle", "middle"}, {"Ring", "ring"}, {"Pinky", "pinky"}}, 1,
      3);
  m.knownPrefixes = {"HeadTop",          "LeftToe_End",    "RightToe_End",    "LeftHandThumb4",
                     "RightHandThumb4",  "LeftHandIndex4", "RightHandIndex4", "LeftHandMiddle4",
                     "RightHandMiddle4", "LeftHandRing4",  "RightHandRing4",  "LeftHandPinky4",
                     "RightHandPinky4",  "LeftInHand",     "RightInHand",     "LeftForeArmRoll",
                     "RightForeArmRoll", "LeftArmRoll",    "RightArmRoll"};
  return m;
}

NameMap daz() {
  NameMap m;
  m.name = "daz";
  m.description = "Daz/Poser-style names (hip, abdomen, chest, lCollar, lShldr, lThigh, lShin)";
  Entries& e = m.joints;
  e = {{"hip", "HumanoidRoot"}, {"pelvis", "sacroiliac"}, {"abdomen", "vl5"}, {"abdomen2", "vl1"},
       {"chest", "vt6"},        {"chestUpper", "vt1"},    {"neck", "vc4"},    {"neckUpper", "vc2"},
       {"head", "skullbase"},   {"leftEye", ""},          {"rightEye", ""}};
  bothSides(e, "#Collar", "sternoclavicular", "l", "r");
  bothSides(e, "#Shldr", "shoulder", "l", "r");
  bothSides(e, "#ShldrBend", "shoulder", "l", "r");
  bothSides(e, "#ShldrTwist", "", "l", "r");
  bothSides(e, "#ForeArm", "elbow", "l", "r");
  bothSides(e, "#ForearmBend", "elbow", "l", "r");
  bothSides(e, "#ForearmTwist", "", "l", "r");
  bothSides(e, "#Hand", "wrist", "l", "r");
  bothSides(e, "#Buttock", "", "l", "r");
  bothSides(e, "#Thigh", "hip", "l", "r");
  bothSides(e, "#ThighBend", "hip", "l", "r");
  bothSides(e, "#ThighTwist", "", "l", "r");
  bothSides(e, "#Shin", "knee", "l", "r");
  bothSides(e, "#Foot", "ankle", "l", "r");
  bothSides(e, "#Toe", "midtarsal", "l", "r");
  bothSides(e, "#Metatarsals", "subtalar", "l", "r");
  fingers(e, "l", "r", "", "",
          {{"Thumb", "thumb"}, {"Index", "index"}, {"Mid", "middle"}, {"Ring", "ring"}, {"Pinky", "pinky"}},
          1, 3);
  return m;
}

NameMap makehumanDefault() {
  NameMap m;
  m.name = "makehuman-default";
  m.description = "MakeHuman default rig (root, spine05..01, upperleg01.L, lowerarm01.L, finger2-1.L)";
  Entries& e = m.joints;
  e = {{"root", "HumanoidRoot"}, {"spine05", "vl5"},   {"spine04", "vl3"}, {"spine03", "vl1"},
       {"spine02", "vt10"},      {"spine01", "vt6"},   {"neck01", "vc4"},  {"neck02", "vc2"},
       {"neck03", ""},           {"head", "skullbase"}};
  bothSides(e, "pelvis.#", "", "L", "R");
  bothSides(e, "upperleg01.#", "hip", "L", "R");
  bothSides(e, "upperleg02.#", "", "L", "R");
  bothSides(e, "lowerleg01.#", "knee", "L", "R");
  bothSides(e, "lowerleg02.#", "", "L", "R");
  bothSides(e, "foot.#", "ankle", "L", "R");
  bothSides(e, "toe2-1.#", "midtarsal", "L", "R");
  bothSides(e, "clavicle.#", "sternoclavicular", "L", "R");
  bothSides(e, "shoulder01.#", "acromioclavicular", "L", "R");
  bothSides(e, "upperarm01.#", "shoulder", "L", "R");
  bothSides(e, "upperarm02.#", "", "L", "R");
  bothSides(e, "lowerarm01.#", "elbow", "L", "R");
  bothSides(e, "lowerarm02.#", "", "L", "R");
  bothSides(e, "wrist.#", "wrist", "L", "R");
  bothSides(e, "metacarpal1.#", "index0", "L", "R");
  bothSides(e, "metacarpal2.#", "middle0", "L", "R");
  bothSides(e, "metacarpal3.#", "ring0", "L", "R");
  bothSides(e, "metacarpal4.#", "pinky0", "L", "R");
  const std::vector<std::pair<std::string, std::string>> digits = {
      {"1", "thumb"}, {"2", "index"}, {"3", "middle"}, {"4", "ring"}, {"5", "pinky"}};
  for (const auto& [digit, finger] : digits) {
    for (int n = 1; n <= 3; ++n) {
      bothSides(e, "finger" + digit + "-" + std::to_string(n) + ".#", finger + std::to_string(n), "L", "R");
    }
  }
  m.knownPrefixes = {"toe",        "metatarsal", "jaw",   "tongue",      "oris", "levator", "risorius",
                     "temporalis", "special",    "oculi", "orbicularis", "eye.", "breast"};
  return m;
}

NameMap makehumanGame() {
  NameMap m;
  m.name = "makehuman-game";
  m.description = "older MakeHuman game rig (Root, Hips, Spine1-3, UpArm_L, LoArm_L, UpLeg_L, LoLeg_L)";
  Entries& e = m.joints;
  e = {{"Root", "HumanoidRoot"}, {"Hips", "sacroiliac"}, {"Spine1", "vl5"},    {"Spine2", "vt10"},
       {"Spine3", "vt6"},        {"Neck", "vc4"},        {"Head", "skullbase"}};
  bothSides(e, "Clavicle_#", "sternoclavicular", "L", "R");
  bothSides(e, "UpArm_#", "shoulder", "L", "R");
  bothSides(e, "LoArm_#", "elbow", "L", "R");
  bothSides(e, "Hand_#", "wrist", "L", "R");
  bothSides(e, "UpLeg_#", "hip", "L", "R");
  bothSides(e, "LoLeg_#", "knee", "L", "R");
  bothSides(e, "Foot_#", "ankle", "L", "R");
  bothSides(e, "Toe_#", "midtarsal", "L", "R");
  const std::vector<std::pair<std::string, std::string>> names = {
      {"Thumb", "thumb"}, {"Index", "index"}, {"Middle", "middle"}, {"Ring", "ring"}, {"Pinky", "pinky"}};
  for (const auto& [bvhFinger, finger] : names) {
    for (int n = 1; n <= 3; ++n) {
      bothSides(e, bvhFinger + std::to_string(n) + "_#", finger + std::to_string(n), "L", "R");
    }
  }
  m.knownPrefixes = {"__", "Jaw", "Tongue", "Eye_"};
  return m;
}

}  // namespace

std::span<const NameMap> builtinNameMaps() {
  static const std::vector<NameMap> maps = {cmuMotionBuilder(), motionBuilder(), daz(), makehumanDefault(),
                                            makehumanGame()};
  return maps;
}

}  // namespace station::animation
