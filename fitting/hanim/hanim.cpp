#include "fitting/hanim/hanim.h"

#include <array>
#include <string>
#include <unordered_map>

namespace station::hanim {
namespace {

struct JointRow {
  const char* name;
  const char* alias;
  const char* parent;  // effective parent at LOA 2 (hanim-facts §2.2), "" for the root
  int loa;
  const char* segment;
  const char* segmentAlias;
  double centre[3];
};

// hanim-facts §2, rows with LOA <= 2, in table order (this order is the export order, never change it).
// Spine parents are the LOA-2 effective parents of §2.2, not the LOA-3 tree parents.
constexpr std::array<JointRow, kJointCount> kJointRows = {{
    {"HumanoidRoot", "humanoid_root", "", 0, "sacrum", "sacrum", {0.0000, 0.8240, 0.0277}},
    {"sacroiliac", "sacroiliac", "HumanoidRoot", 1, "pelvis", "pelvis", {0.0000, 0.9149, 0.0016}},
    {"l_hip", "l_hip", "sacroiliac", 1, "l_thigh", "l_thigh", {0.0961, 0.9124, -0.0001}},
    {"l_knee", "l_knee", "l_hip", 1, "l_calf", "l_calf", {0.1040, 0.4867, 0.0308}},
    {"l_ankle", "l_talocrural", "l_knee", 1, "l_hindfoot", "l_talus", {0.1101, 0.0656, -0.0736}},
    {"l_subtalar",
     "l_tarsometatarsal_2",
     "l_ankle",
     2,
     "l_midproximal",
     "l_metatarsal_2",
     {0.1086, 0.0001, -0.0368}},
    {"l_midtarsal",
     "l_metatarsophalangeal_2",
     "l_subtalar",
     1,
     "l_middistal",
     "l_tarsal_proximal_phalanx_2",
     {0.1086, 0.0001, 0.0368}},
    {"l_metatarsal",
     "l_tarsal_distal_interphalangeal_2",
     "l_midtarsal",
     2,
     "l_forefoot",
     "l_tarsal_distal_phalanx_2",
     {0.1086, 0.0000, 0.0762}},
    {"r_hip", "r_hip", "sacroiliac", 1, "r_thigh", "r_thigh", {-0.0950, 0.9171, 0.0029}},
    {"r_knee", "r_knee", "r_hip", 1, "r_calf", "r_calf", {-0.0867, 0.4913, 0.0318}},
    {"r_ankle", "r_talocrural", "r_knee", 1, "r_hindfoot", "r_talus", {-0.0801, 0.0712, -0.0766}},
    {"r_subtalar",
     "r_tarsometatarsal_2",
     "r_ankle",
     2,
     "r_midproximal",
     "r_metatarsal_2",
     {-0.0801, 0.0000, -0.0368}},
    {"r_midtarsal",
     "r_metatarsophalangeal_2",
     "r_subtalar",
     1,
     "r_middistal",
     "r_tarsal_proximal_phalanx_2",
     {-0.0801, 0.0000, 0.0368}},
    {"r_metatarsal",
     "r_tarsal_distal_interphalangeal_2",
     "r_midtarsal",
     2,
     "r_forefoot",
     "r_tarsal_distal_phalanx_2",
     {-0.0801, 0.0039, 0.0732}},
    {"vl5", "vl5", "HumanoidRoot", 1, "l5", "l5", {0.0028, 1.0568, -0.0776}},
    {"vl3", "vl3", "vl5", 2, "l3", "l3", {0.0041, 1.1276, -0.0796}},
    {"vl1", "vl1", "vl3", 2, "l1", "l1", {0.0048, 1.1912, -0.0805}},
    {"vt10", "vt10", "vl1", 2, "t10", "t10", {0.0056, 1.2848, -0.0822}},
    {"vt6", "vt6", "vt10", 2, "t6", "t6", {0.0059, 1.3866, -0.0800}},
    {"vt1", "vt1", "vt6", 2, "t1", "t1", {0.0065, 1.4951, -0.0387}},
    {"vc4", "vc4", "vt1", 2, "c4", "c4", {0.0066, 1.5662, -0.0084}},
    {"vc2", "vc2", "vc4", 2, "c2", "c2", {0.0066, 1.5928, -0.0103}},
    {"skullbase", "skullbase", "vc2", 1, "skull", "skull", {0.0044, 1.6209, 0.0236}},
    {"l_sternoclavicular",
     "l_sternoclavicular",
     "vt1",
     2,
     "l_clavicle",
     "l_clavicle",
     {0.0820, 1.4488, -0.0353}},
    {"l_acromioclavicular",
     "l_acromioclavicular",
     "l_sternoclavicular",
     2,
     "l_scapula",
     "l_scapula",
     {0.0962, 1.4269, -0.0424}},
    {"l_shoulder",
     "l_shoulder",
     "l_acromioclavicular",
     1,
     "l_upperarm",
     "l_upperarm",
     {0.2029, 1.4376, -0.0387}},
    {"l_elbow", "l_elbow", "l_shoulder", 1, "l_forearm", "l_forearm", {0.2014, 1.1357, -0.0682}},
    {"l_wrist", "l_radiocarpal", "l_elbow", 1, "l_hand", "l_carpal", {0.1984, 0.8663, -0.0583}},
    {"l_thumb1",
     "l_carpometacarpal_1",
     "l_wrist",
     2,
     "l_thumb_metacarpal",
     "l_metacarpal_1",
     {0.1924, 0.8472, -0.0534}},
    {"l_thumb2",
     "l_metacarpophalangeal_1",
     "l_thumb1",
     2,
     "l_thumb_proximal",
     "l_carpal_proximal_phalanx_1",
     {0.1951, 0.8226, 0.0246}},
    {"l_thumb3",
     "l_carpal_interphalangeal_1",
     "l_thumb2",
     2,
     "l_thumb_distal",
     "l_carpal_distal_phalanx_1",
     {0.1955, 0.8159, 0.0464}},
    {"l_index0",
     "l_carpometacarpal_2",
     "l_wrist",
     2,
     "l_index_metacarpal",
     "l_metacarpal_2",
     {0.1983, 0.8024, -0.0280}},
    {"l_index1",
     "l_metacarpophalangeal_2",
     "l_index0",
     2,
     "l_index_proximal",
     "l_carpal_proximal_phalanx_2",
     {0.1983, 0.7815, -0.0280}},
    {"l_index2",
     "l_carpal_proximal_interphalangeal_2",
     "l_index1",
     2,
     "l_index_middle",
     "l_carpal_middle_phalanx_2",
     {0.2017, 0.7363, -0.0248}},
    {"l_index3",
     "l_carpal_distal_interphalangeal_2",
     "l_index2",
     2,
     "l_index_distal",
     "l_carpal_distal_phalanx_2",
     {0.2028, 0.7139, -0.0236}},
    {"l_middle0",
     "l_carpometacarpal_3",
     "l_wrist",
     2,
     "l_middle_metacarpal",
     "l_metacarpal_3",
     {0.1987, 0.8029, -0.0530}},
    {"l_middle1",
     "l_metacarpophalangeal_3",
     "l_middle0",
     2,
     "l_middle_proximal",
     "l_carpal_proximal_phalanx_3",
     {0.1987, 0.7818, -0.0530}},
    {"l_middle2",
     "l_carpal_proximal_interphalangeal_3",
     "l_middle1",
     2,
     "l_middle_middle",
     "l_carpal_middle_phalanx_3",
     {0.2013, 0.7273, -0.0503}},
    {"l_middle3",
     "l_carpal_distal_interphalangeal_3",
     "l_middle2",
     2,
     "l_middle_distal",
     "l_carpal_distal_phalanx_3",
     {0.2026, 0.7011, -0.0494}},
    {"l_ring0",
     "l_carpometacarpal_4",
     "l_wrist",
     2,
     "l_ring_metacarpal",
     "l_metacarpal_4",
     {0.1956, 0.8019, -0.0794}},
    {"l_ring1",
     "l_metacarpophalangeal_4",
     "l_ring0",
     2,
     "l_ring_proximal",
     "l_carpal_proximal_phalanx_4",
     {0.1956, 0.7815, -0.0794}},
    {"l_ring2",
     "l_carpal_proximal_interphalangeal_4",
     "l_ring1",
     2,
     "l_ring_middle",
     "l_carpal_middle_phalanx_4",
     {0.1973, 0.7287, -0.0777}},
    {"l_ring3",
     "l_carpal_distal_interphalangeal_4",
     "l_ring2",
     2,
     "l_ring_distal",
     "l_carpal_distal_phalanx_4",
     {0.1983, 0.7045, -0.0767}},
    {"l_pinky0",
     "l_carpometacarpal_5",
     "l_wrist",
     2,
     "l_pinky_metacarpal",
     "l_metacarpal_5",
     {0.1925, 0.8066, -0.1036}},
    {"l_pinky1",
     "l_metacarpophalangeal_5",
     "l_pinky0",
     2,
     "l_pinky_proximal",
     "l_carpal_proximal_phalanx_5",
     {0.1925, 0.7866, -0.1036}},
    {"l_pinky2",
     "l_carpal_proximal_interphalangeal_5",
     "l_pinky1",
     2,
     "l_pinky_middle",
     "l_carpal_middle_phalanx_5",
     {0.1938, 0.7452, -0.1024}},
    {"l_pinky3",
     "l_carpal_distal_interphalangeal_5",
     "l_pinky2",
     2,
     "l_pinky_distal",
     "l_carpal_distal_phalanx_5",
     {0.1948, 0.7277, -0.1017}},
    {"r_sternoclavicular",
     "r_sternoclavicular",
     "vt1",
     2,
     "r_clavicle",
     "r_clavicle",
     {-0.0694, 1.4600, -0.0330}},
    {"r_acromioclavicular",
     "r_acromioclavicular",
     "r_sternoclavicular",
     2,
     "r_scapula",
     "r_scapula",
     {-0.0836, 1.4281, -0.0401}},
    {"r_shoulder",
     "r_shoulder",
     "r_acromioclavicular",
     1,
     "r_upperarm",
     "r_upperarm",
     {-0.1907, 1.4407, -0.0325}},
    {"r_elbow", "r_elbow", "r_shoulder", 1, "r_forearm", "r_forearm", {-0.1949, 1.1388, -0.0620}},
    {"r_wrist", "r_radiocarpal", "r_elbow", 1, "r_hand", "r_carpal", {-0.1959, 0.8694, -0.0521}},
    {"r_thumb1",
     "r_carpometacarpal_1",
     "r_wrist",
     2,
     "r_thumb_metacarpal",
     "r_metacarpal_1",
     {-0.1899, 0.8502, -0.0473}},
    {"r_thumb2",
     "r_metacarpophalangeal_1",
     "r_thumb1",
     2,
     "r_thumb_proximal",
     "r_carpal_proximal_phalanx_1",
     {-0.1874, 0.8256, 0.0306}},
    {"r_thumb3",
     "r_carpal_interphalangeal_1",
     "r_thumb2",
     2,
     "r_thumb_distal",
     "r_carpal_distal_phalanx_1",
     {-0.1864, 0.8190, 0.0506}},
    {"r_index0",
     "r_carpometacarpal_2",
     "r_wrist",
     2,
     "r_index_metacarpal",
     "r_metacarpal_2",
     {-0.1983, 0.8024, -0.0280}},
    {"r_index1",
     "r_metacarpophalangeal_2",
     "r_index0",
     2,
     "r_index_proximal",
     "r_carpal_proximal_phalanx_2",
     {-0.1961, 0.8055, -0.0218}},
    {"r_index2",
     "r_carpal_proximal_interphalangeal_2",
     "r_index1",
     2,
     "r_index_middle",
     "r_carpal_middle_phalanx_2",
     {-0.1954, 0.7393, -0.0185}},
    {"r_index3",
     "r_carpal_distal_interphalangeal_2",
     "r_index2",
     2,
     "r_index_distal",
     "r_carpal_distal_phalanx_2",
     {-0.1945, 0.7169, -0.0173}},
    {"r_middle0",
     "r_carpometacarpal_3",
     "r_wrist",
     2,
     "r_middle_metacarpal",
     "r_metacarpal_3",
     {-0.1972, 0.8060, -0.0468}},
    {"r_middle1",
     "r_metacarpophalangeal_3",
     "r_middle0",
     2,
     "r_middle_proximal",
     "r_carpal_proximal_phalanx_3",
     {-0.1972, 0.7849, -0.0468}},
    {"r_middle2",
     "r_carpal_proximal_interphalangeal_3",
     "r_middle1",
     2,
     "r_middle_middle",
     "r_carpal_middle_phalanx_3",
     {-0.1950, 0.7304, -0.0441}},
    {"r_middle3",
     "r_carpal_distal_interphalangeal_3",
     "r_middle2",
     2,
     "r_middle_distal",
     "r_carpal_distal_phalanx_3",
     {-0.1939, 0.7042, -0.0432}},
    {"r_ring0",
     "r_carpometacarpal_4",
     "r_wrist",
     2,
     "r_ring_metacarpal",
     "r_metacarpal_4",
     {-0.1951, 0.8049, -0.0732}},
    {"r_ring1",
     "r_metacarpophalangeal_4",
     "r_ring0",
     2,
     "r_ring_proximal",
     "r_carpal_proximal_phalanx_4",
     {-0.1951, 0.7845, -0.0732}},
    {"r_ring2",
     "r_carpal_proximal_interphalangeal_4",
     "r_ring1",
     2,
     "r_ring_middle",
     "r_carpal_middle_phalanx_4",
     {-0.1920, 0.7318, -0.0716}},
    {"r_ring3",
     "r_carpal_distal_interphalangeal_4",
     "r_ring2",
     2,
     "r_ring_distal",
     "r_carpal_distal_phalanx_4",
     {-0.1908, 0.7077, -0.0706}},
    {"r_pinky0",
     "r_carpometacarpal_5",
     "r_wrist",
     2,
     "r_pinky_metacarpal",
     "r_metacarpal_5",
     {-0.1926, 0.8096, -0.0975}},
    {"r_pinky1",
     "r_metacarpophalangeal_5",
     "r_pinky0",
     2,
     "r_pinky_proximal",
     "r_carpal_proximal_phalanx_5",
     {-0.1926, 0.7896, -0.0975}},
    {"r_pinky2",
     "r_carpal_proximal_interphalangeal_5",
     "r_pinky1",
     2,
     "r_pinky_middle",
     "r_carpal_middle_phalanx_5",
     {-0.1902, 0.7483, -0.0963}},
    {"r_pinky3",
     "r_carpal_distal_interphalangeal_5",
     "r_pinky2",
     2,
     "r_pinky_distal",
     "r_carpal_distal_phalanx_5",
     {-0.1908, 0.7540, -0.0960}},
}};

struct SiteRow {
  const char* name;
  const char* alias;
  const char* segment;
  double position[3];
};

// hanim-facts §3: every non-viewpoint site of the LOA-3 template (translation column), in table order,
// plus HAnim 2.0-only points the fitting needs, marked by kEstimatedSites below.
constexpr std::array<SiteRow, 92> kSiteRows = {{
    {"r_iliocristale", "r_iliocristale", "pelvis", {-0.1525, 1.0628, 0.0035}},
    {"r_trochanterion", "r_trochanterion", "pelvis", {-0.1689, 0.8419, 0.0352}},
    {"l_iliocristale", "l_iliocristale", "pelvis", {0.1612, 1.0537, 0.0008}},
    {"l_trochanterion", "l_trochanterion", "pelvis", {0.1677, 0.8336, 0.0303}},
    {"r_asis", "r_asis", "pelvis", {-0.0887, 1.0021, 0.1112}},
    {"l_asis", "l_asis", "pelvis", {0.0925, 0.9983, 0.1052}},
    {"r_psis", "r_psis", "pelvis", {-0.0716, 1.0190, -0.1138}},
    {"l_psis", "l_psis", "pelvis", {0.0774, 1.0190, -0.1151}},
    {"crotch", "crotch", "pelvis", {0.0034, 0.8266, 0.0257}},
    {"l_knee_crease", "l_knee_crease", "l_thigh", {0.0993, 0.4881, -0.0309}},
    {"l_femoral_lateral_epicn", "l_femoral_lateral_epicondyle", "l_thigh", {0.1598, 0.4967, 0.0297}},
    {"l_femoral_medial_epicn", "l_femoral_medial_epicondyle", "l_thigh", {0.0398, 0.4946, 0.0303}},
    {"l_lateral_malleolus", "l_lateral_malleolus", "l_hindfoot", {0.1308, 0.0597, -0.1032}},
    {"l_medial_malleolus", "l_medial_malleolus", "l_hindfoot", {0.0890, 0.0716, -0.0881}},
    {"l_sphyrion", "l_sphyrion", "l_hindfoot", {0.0890, 0.0575, -0.0943}},
    {"l_calcaneous_post", "l_calcaneus_posterior", "l_hindfoot", {0.0974, 0.0259, -0.1171}},
    {"l_metatarsal_pha1", "l_metatarsal_phalanx_1", "l_middistal", {0.0816, 0.0232, 0.0106}},
    {"l_forefoot_tip", "", "l_forefoot", {0.1354, 0.0016, 0.1476}},
    {"l_metatarsal_pha5", "l_metatarsal_phalanx_5", "l_forefoot", {0.1825, 0.0070, 0.0928}},
    {"l_digit2", "l_tarsal_distal_phalanx_2", "l_forefoot", {0.1195, 0.0079, 0.1433}},
    {"r_knee_crease", "r_knee_crease", "r_thigh", {-0.0825, 0.4932, -0.0326}},
    {"r_femoral_lateral_epicn", "r_femoral_lateral_epicondyle", "r_thigh", {-0.1421, 0.4992, 0.0310}},
    {"r_femoral_medial_epicn", "r_femoral_medial_epicondyle", "r_thigh", {-0.0221, 0.5014, 0.0289}},
    {"r_lateral_malleolus", "r_lateral_malleolus", "r_hindfoot", {-0.1006, 0.0658, -0.1075}},
    {"r_medial_malleolus", "r_medial_malleolus", "r_hindfoot", {-0.0591, 0.0760, -0.0928}},
    {"r_sphyrion", "r_sphyrion", "r_hindfoot", {-0.0603, 0.0610, -0.1002}},
    {"r_calcaneous_post", "r_calcaneus_posterior", "r_hindfoot", {-0.0692, 0.0297, -0.1221}},
    {"r_metatarsal_pha1", "r_metatarsal_phalanx_1", "r_middistal", {-0.0521, 0.0260, 0.0127}},
    {"r_forefoot_tip", "", "r_forefoot", {-0.1043, 0.0227, 0.1450}},
    {"r_metatarsal_pha5", "r_metatarsal_phalanx_5", "r_forefoot", {-0.1523, 0.0166, 0.0895}},
    {"r_digit2", "r_tarsal_distal_phalanx_2", "r_forefoot", {-0.0883, 0.0134, 0.1383}},
    {"waist_preferred_post", "waist_preferred_posterior", "l5", {0.0000, 1.0915, -0.1091}},
    {"navel", "navel", "l5", {0.0069, 1.0966, 0.1017}},
    {"r_rib10", "r_rib10", "l2", {-0.0711, 1.1941, 0.1016}},
    {"l_rib10", "l_rib10", "l2", {0.0871, 1.1925, 0.0992}},
    {"rib10_midspine", "", "l2", {0.0049, 1.1908, -0.1113}},
    {"substernale", "substernale", "t10", {0.0085, 1.2995, 0.1147}},
    {"r_thelion", "r_thelion", "t9", {-0.0736, 1.3385, 0.1217}},
    {"l_thelion", "l_thelion", "t9", {0.0918, 1.3382, 0.1192}},
    {"suprasternale", "suprasternale", "t1", {0.0084, 1.4714, 0.0551}},
    {"cervicale", "cervicale", "t1", {0.0064, 1.5200, -0.0815}},
    {"r_neck_base", "r_neck_base", "c7", {-0.0419, 1.5149, -0.0220}},
    {"l_neck_base", "l_neck_base", "c7", {0.0646, 1.5141, -0.0380}},
    {"skull_tip", "skull_vertex", "skull", {0.0050, 1.7504, 0.0055}},
    {"sellion", "sellion", "skull", {0.0058, 1.6316, 0.0852}},
    {"r_infraorbitale", "r_infraorbitale", "skull", {-0.0237, 1.6171, 0.0752}},
    {"l_infraorbitale", "l_infraorbitale", "skull", {0.0341, 1.6171, 0.0752}},
    {"supramenton", "supramenton", "skull", {0.0061, 1.5410, 0.0805}},
    {"r_tragion", "r_tragion", "skull", {-0.0646, 1.6347, 0.0302}},
    {"r_gonion", "r_gonion", "skull", {-0.0520, 1.5529, 0.0347}},
    {"l_tragion", "l_tragion", "skull", {0.0739, 1.6348, 0.0282}},
    {"l_gonion", "l_gonion", "skull", {0.0631, 1.5530, 0.0330}},
    {"nuchale", "nuchale", "skull", {0.0039, 1.5972, -0.0796}},
    {"temporomandibular_l_site", "", "jaw", {0.0450, 1.6300, 0.0000}},
    {"temporomandibular_r_site", "", "jaw", {-0.0450, 1.6300, 0.0000}},
    {"l_clavicale", "l_clavicle", "l_clavicle", {0.0271, 1.4943, 0.0394}},
    {"l_acromion", "l_acromion", "l_clavicle", {0.2032, 1.4760, -0.0490}},
    {"l_axilla_ant", "l_axilla_proximal", "l_clavicle", {0.1777, 1.4065, -0.0075}},
    {"l_axilla_post", "l_axilla_distal", "l_clavicle", {0.1706, 1.4072, -0.0875}},
    {"l_humeral_lateral_epicn", "l_humeral_lateral_epicondyle", "l_upperarm", {0.2280, 1.1482, -0.1100}},
    {"l_radial_styloid", "l_radial_styloid", "l_forearm", {0.1901, 0.8645, -0.0415}},
    {"l_olecranon", "l_olecranon", "l_forearm", {0.1962, 1.1375, -0.1123}},
    {"l_humeral_medial_epicn", "l_humeral_medial_epicondyle", "l_forearm", {0.1735, 1.1272, -0.1113}},
    {"l_radiale", "l_radiale", "l_forearm", {0.2182, 1.1212, -0.1167}},
    {"l_metacarpal_pha2", "l_metacarpal_phalanx_2", "l_hand", {0.2009, 0.8139, -0.0237}},
    {"l_ulnar_styloid", "l_ulnar_styloid", "l_hand", {0.2142, 0.8529, -0.0648}},
    {"l_metacarpal_pha5", "l_metacarpal_phalanx_5", "l_hand", {0.1929, 0.7860, -0.1122}},
    {"l_thumb_distal_tip", "l_carpal_distal_phalanx_1", "l_thumb_distal", {0.1982, 0.8061, 0.0759}},
    {"l_index_distal_tip", "l_carpal_distal_phalanx_2", "l_index_distal", {0.2089, 0.6858, -0.0245}},
    {"l_dactylion", "l_dactylion", "l_index_distal", {0.2056, 0.6743, -0.0482}},
    {"l_middle_distal_tip", "l_carpal_distal_phalanx_3", "l_middle_distal", {0.2080, 0.6731, -0.0491}},
    {"l_ring_distal_tip", "l_carpal_distal_phalanx_4", "l_ring_distal", {0.2035, 0.6750, -0.0756}},
    {"l_pinky_distal_tip", "l_carpal_distal_phalanx_5", "l_pinky_distal", {0.2014, 0.7009, -0.1012}},
    {"r_clavicale", "r_clavicle", "r_clavicle", {-0.0115, 1.4943, 0.0400}},
    {"r_acromion", "r_acromion", "r_clavicle", {-0.1905, 1.4791, -0.0431}},
    {"r_axilla_ant", "r_axilla_proximal", "r_clavicle", {-0.1626, 1.4072, -0.0031}},
    {"r_axilla_post", "r_axilla_distal", "r_clavicle", {-0.1603, 1.4098, -0.0826}},
    {"r_humeral_lateral_epicn", "r_humeral_lateral_epicondyle", "r_upperarm", {-0.2224, 1.1517, -0.1033}},
    {"r_radial_styloid", "r_radial_styloid", "r_forearm", {-0.1884, 0.8676, -0.0360}},
    {"r_olecranon", "r_olecranon", "r_forearm", {-0.1907, 1.1405, -0.1065}},
    {"r_humeral_medial_epicn", "r_humeral_medial_epicondyle", "r_forearm", {-0.1680, 1.1298, -0.1062}},
    {"r_radiale", "r_radiale", "r_forearm", {-0.2130, 1.1305, -0.1091}},
    {"r_metacarpal_pha2", "r_metacarpal_phalanx_2", "r_hand", {-0.1977, 0.8169, -0.0177}},
    {"r_ulnar_styloid", "r_ulnar_styloid", "r_hand", {-0.2117, 0.8562, -0.0584}},
    {"r_metacarpal_pha5", "r_metacarpal_phalanx_5", "r_hand", {-0.1929, 0.7890, -0.1064}},
    {"r_thumb_distal_tip", "r_carpal_distal_phalanx_1", "r_thumb_distal", {-0.1869, 0.8090, 0.0820}},
    {"r_index_distal_tip", "r_carpal_distal_phalanx_2", "r_index_distal", {-0.1980, 0.6883, -0.0180}},
    {"r_dactylion", "r_dactylion", "r_index_distal", {-0.1941, 0.6772, -0.0423}},
    {"r_middle_distal_tip", "r_carpal_distal_phalanx_3", "r_middle_distal", {-0.1969, 0.6758, -0.0427}},
    {"r_ring_distal_tip", "r_carpal_distal_phalanx_4", "r_ring_distal", {-0.1934, 0.6778, -0.0693}},
    {"r_pinky_distal_tip", "r_carpal_distal_phalanx_5", "r_pinky_distal", {-0.1938, 0.7035, -0.0949}},
    // 2.0-only: menton, the lowest point of the chin; no table value, estimated 1.6 cm below supramenton.
    {"menton", "menton", "skull", {0.0, 1.5250, 0.0700}},
}};
constexpr std::array<std::string_view, 1> kEstimatedSites = {"menton"};

// LOA-3 segments named by template sites, folded into the LOA-2 segment of their nearest present
// ancestor joint (vl2 -> vl3, vt9 -> vt10, vc7 -> vt1, temporomandibular -> skullbase).
std::string_view loa2SegmentOf(std::string_view segment) {
  if (segment == "l2") return "l3";
  if (segment == "t9") return "t10";
  if (segment == "c7") return "t1";
  if (segment == "jaw") return "skull";
  return segment;
}

Side sideOf(std::string_view name) {
  if (name.starts_with("l_")) return Side::kLeft;
  if (name.starts_with("r_")) return Side::kRight;
  return Side::kCentre;
}

std::string otherSide(std::string_view name) {
  std::string other(name);
  other[0] = other[0] == 'l' ? 'r' : 'l';
  return other;
}

struct Tables {
  std::vector<JointDef> joints;
  std::vector<SiteDef> sites;
  std::unordered_map<std::string_view, int> jointByName;
  std::unordered_map<std::string_view, int> segmentByName;
  std::unordered_map<std::string_view, int> siteByName;
};

// The generic body is symmetric: the spec's right-side centres are not a mirror of its left side
// (hanim-facts §2 "Known oddities": r_hip, r_knee, r_wrist... differ by up to 3 cm, and S3 has typos
// on the right hand such as r_index1 and r_pinky3). The left side has complete, consistent values,
// so we keep the left side, mirror it to the right (x -> -x), and put centre joints and sites on
// the mid-sagittal plane (x = 0; the table's spine is 3-7 mm off it).
Eigen::Vector3d symmetricLeftOrCentre(const Eigen::Vector3d& p, Side side) {
  Eigen::Vector3d q = p;
  if (side == Side::kCentre) q.x() = 0.0;
  return q;
}

Tables buildTables() {
  Tables t;
  t.joints.reserve(kJointCount);
  for (int i = 0; i < kJointCount; ++i) {
    const JointRow& row = kJointRows[i];
    JointDef def;
    def.name = row.name;
    def.alias = row.alias;
    def.loa = row.loa;
    def.segment = row.segment;
    def.segmentAlias = row.segmentAlias;
    def.side = sideOf(def.name);
    def.tableCentre = Eigen::Vector3d(row.centre[0], row.centre[1], row.centre[2]);
    t.joints.push_back(def);
    t.jointByName.emplace(def.name, i);
    t.jointByName.emplace(def.alias, i);
    t.segmentByName.emplace(def.segment, i);
    t.segmentByName.emplace(def.segmentAlias, i);
  }
  for (int i = 0; i < kJointCount; ++i) {
    JointDef& def = t.joints[i];
    const std::string_view parent = kJointRows[i].parent;
    def.parent = parent.empty() ? -1 : t.jointByName.at(parent);
    def.mirror = def.side == Side::kCentre ? i : t.jointByName.at(otherSide(def.name));
  }
  for (JointDef& def : t.joints) {
    if (def.side == Side::kRight) {
      def.centre = t.joints[def.mirror].tableCentre;
      def.centre.x() = -def.centre.x();
      def.source = PositionSource::kMirrored;
    } else {
      def.centre = symmetricLeftOrCentre(def.tableCentre, def.side);
    }
  }

  t.sites.reserve(kSiteRows.size());
  for (std::size_t i = 0; i < kSiteRows.size(); ++i) {
    const SiteRow& row = kSiteRows[i];
    SiteDef def;
    def.name = row.name;
    def.alias = row.alias;
    def.segment = row.segment;
    def.joint = t.segmentByName.at(loa2SegmentOf(def.segment));
    def.side = sideOf(def.name);
    def.tablePosition = Eigen::Vector3d(row.position[0], row.position[1], row.position[2]);
    t.sites.push_back(def);
    t.siteByName.emplace(def.name, static_cast<int>(i));
    if (!def.alias.empty()) t.siteByName.emplace(def.alias, static_cast<int>(i));
  }
  for (std::size_t i = 0; i < t.sites.size(); ++i) {
    SiteDef& def = t.sites[i];
    def.mirror = def.side == Side::kCentre ? static_cast<int>(i) : t.siteByName.at(otherSide(def.name));
    bool estimated = false;
    for (std::string_view e : kEstimatedSites)
      estimated = estimated || e == def.name;
    if (def.side == Side::kRight) {
      def.position = t.sites[def.mirror].tablePosition;
      def.position.x() = -def.position.x();
      def.source = PositionSource::kMirrored;
    } else {
      def.position = symmetricLeftOrCentre(def.tablePosition, def.side);
      def.source = estimated ? PositionSource::kEstimated : PositionSource::kTable;
    }
  }
  return t;
}

const Tables& tables() {
  static const Tables t = buildTables();
  return t;
}

std::optional<int> lookup(const std::unordered_map<std::string_view, int>& map, std::string_view name) {
  const auto it = map.find(name);
  if (it == map.end()) return std::nullopt;
  return it->second;
}

}  // namespace

std::span<const JointDef> joints() {
  return tables().joints;
}
std::span<const SiteDef> sites() {
  return tables().sites;
}

std::optional<int> jointIndex(std::string_view name) {
  return lookup(tables().jointByName, name);
}
std::optional<int> segmentIndex(std::string_view name) {
  return lookup(tables().segmentByName, name);
}
std::optional<int> siteIndex(std::string_view name) {
  return lookup(tables().siteByName, name);
}

int parentAtLoa(int joint, int loa) {
  if (joint < 0 || joint >= kJointCount) return -1;
  int p = tables().joints[joint].parent;
  while (p >= 0 && tables().joints[p].loa > loa)
    p = tables().joints[p].parent;
  return p;
}

std::vector<int> jointsAtLoa(int loa) {
  std::vector<int> out;
  for (int i = 0; i < kJointCount; ++i)
    if (tables().joints[i].loa <= loa) out.push_back(i);
  return out;
}

std::vector<int> children(int joint) {
  std::vector<int> out;
  for (int i = 0; i < kJointCount; ++i)
    if (tables().joints[i].parent == joint && joint >= 0) out.push_back(i);
  return out;
}

bool isAncestorOrSelf(int ancestor, int joint) {
  for (int j = joint; j >= 0; j = tables().joints[j].parent)
    if (j == ancestor) return true;
  return false;
}

}  // namespace station::hanim
