#include "commands.hpp"

#include <filesystem>

namespace rovar::app {

std::string ResolvePath(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::exists(path) || fs::path(path).is_absolute()) return path;
  const fs::path in_source = fs::path(ROVAR_SOURCE_DIR) / path;
  return fs::exists(in_source) ? in_source.lexically_normal().string() : path;
}

// The flags of the trackers that select anchors (track, compare).
const FlagSpec kRecordingFlag = {"data", "DIR", "recording folder", "", "recording"};
const FlagSpec kEpochSpanFlag = {
    "epoch-span", "S",
    "rf, ekf, rovar-graph: ranges within S seconds form one UWB epoch, one fix (unset: 0.1 "
    "s, or the time the stream takes to range 4 anchors where that is longer)",
    ""};
const FlagSpec kSelectorFlag = {
    "selector", "FILE",
    "anchor-selector model of the trackers that select anchors, e.g. "
    "data/models/anchor_selector.yml, or none (default: none for rf, ekf, rovar-graph; the "
    "shipped one for rovar and rovar-net, as they were trained)",
    ""};
const FlagSpec kNetFlag = {"net", "FILE", "FusionNet model of rovar and rovar-net",
                           kShippedFusionNet};
const FlagSpec kBbNetFlag = {"bb-net", "FILE", "BlackBoxNet model of bb", kShippedBlackBoxNet};
const FlagSpec kUnselectedWeightFlag = {
    "unselected-weight", "W",
    "rovar: weight of the ranges of anchors the selector left out (0: the hard gate)", "0.5"};
const FlagSpec kNoLearnedPriorFlag = {"no-learned-prior", "",
                                      "rovar ablation: no (x, y) prior from the network", ""};
const FlagSpec kLearnedWeightsFlag = {
    "learned-weights", "",
    "rovar: the network's attention as the range / VO factor weights (off: weights 1)", ""};
const FlagSpec kMapFlag = {
    "map", "ENV",
    "environment YAML whose walls the selector's ray casts use (auto: the recording's)", ""};
// The EKF settings of the ekf tracker (track, compare); a missing default file leaves the
// built-in defaults (baselines::EkfOptions{}).
const FlagSpec kEkfConfigFlag = {"ekf-config", "FILE",
                                 "EKF settings for ekf (rovar tune-ekf writes them)",
                                 "config/trackers/ekf.yaml"};
// The factor-graph tracker's settings and mode (track, compare).
const FlagSpec kGraphConfigFlag = {"graph-config", "FILE",
                                   "factor-graph settings of rovar-graph and stream",
                                   "config/tracker.yaml"};
const FlagSpec kOnlineFlag = {
    "online", "",
    "rovar-graph: replay in time order through the window smoother (and time each update)", ""};
const FlagSpec kBatchFlag = {"batch", "", "rovar-graph: smooth the whole recording at once", ""};
// Output folders are new or empty (rovar/io/output.hpp) unless the user says --force.
const FlagSpec kForceFlag = {
    "force", "", "write into a non-empty --out folder, replacing rovar's own files there", ""};
const FlagSpec kUncheckedFlag = {
    "unchecked", "",
    "track even when the recording check finds the result meaningless (e.g. anchors on one "
    "line)",
    ""};

// The tracker settings track, compare and experiment share (ConfigFor reads them).
std::vector<FlagSpec> WithTrackerFlags(std::vector<FlagSpec> own) {
  own.insert(own.end(), {kSelectorFlag, kMapFlag, kEkfConfigFlag, kGraphConfigFlag, kEpochSpanFlag,
                         kNetFlag, kBbNetFlag, kUnselectedWeightFlag, kNoLearnedPriorFlag,
                         kLearnedWeightsFlag, kOnlineFlag, kBatchFlag});
  return own;
}

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"simulate",
       "simulate a recording in an environment, or print the calibration report (--report)",
       "",
       {{"env", "FILE", "environment YAML (config/environments/NAME.yaml)", ""},
        {"conditions", "C", "favorable | practical", "favorable"},
        {"motion", "M", "walk | run", "walk"},
        {"agents", "N", "agents on the path, 1..3", "1"},
        {"seed", "S", "random seed", "1"},
        {"path", "NAME", "path of the environment to follow (default: its first)", ""},
        {"laps", "N", "laps of a closed path / traversals of an open one", "1"},
        {"inter-agent", "", "also simulate UWB ranges between the agents' tags", ""},
        {"imu-rate", "HZ",
         "also write imu.csv: each agent's MEMS IMU (BMI088 noise, sim/imu_model.hpp) at HZ; 0: "
         "none",
         "0"},
        {"range-memory", "S",
         "time constant of each tag-anchor link's range error (a Gauss-Markov process, as real "
         "ranges' errors are correlated over time); 0: white",
         "0"},
        {"camera", "C",
         "VO source: model (formula, fast) | render (rendered stereo frames through the ORB "
         "front end, ~50 ms a frame)",
         "model"},
        {"orb-features", "N", "render: ORB feature budget of the front end", "900"},
        {"frames", "DIR", "render: also write the first frames of a0 as PNG here", ""},
        {"frames-max", "N", "render: how many frames --frames writes", "60"},
        {"render-model", "FILE", "render: the renderer's camera and scene parameters",
         "config/sim/camera_render.yaml"},
        {"out", "DIR", "recording folder to write (new or empty)", ""},
        kForceFlag,
        {"uwb-model", "FILE", "UWB channel model", "config/sim/uwb_model.yaml"},
        {"vo-model", "FILE", "VO model", "config/sim/vo_model.yaml"},
        {"report", "", "print simulated vs target (real data, paper) calibration table", ""},
        {"data", "DIR", "real datasets for --report", "../shared/data"}},
       RunSimulate},
      {"inspect",
       "validate a recording and summarise its streams",
       "DIR",
       {{"skip-bad-rows", "", "skip (and count) invalid rows instead of stopping", ""}},
       RunInspect},
      {"track", "run one tracker on a recording and write a TUM trajectory per agent", "",
       WithTrackerFlags({{"method", "NAME", "tracker name (--list shows them)", "vo"},
                         kRecordingFlag,
                         {"out", "DIR", "folder for AGENT.tum files (new or empty)", ""},
                         kForceFlag,
                         kUncheckedFlag,
                         {"list", "", "list the registered trackers", ""}}),
       RunTrack},
      {"eval",
       "evaluate estimated trajectories against a recording's ground truth",
       "",
       {{"gt", "DIR", "recording folder with gt.csv", ""},
        {"est", "DIR", "folder of AGENT.tum estimates", ""},
        {"align", "A", "none | se2 | se3 (Umeyama, for relative trackers)", "none"},
        {"max-gap", "S", "association tolerance to GT, seconds", "0.1"},
        {"csv", "FILE", "also write the table as CSV", ""}},
       RunEval},
      {"compare", "run every registered tracker on a recording and print the ATE table", "",
       WithTrackerFlags(
           {kRecordingFlag,
            {"out", "DIR", "write each tracker's trajectories to OUT/TRACKER/", ""},
            kForceFlag,
            kUncheckedFlag,
            {"methods", "A,B", "comma-separated trackers (default: all registered)", ""}}),
       RunCompare},
      {"experiment",
       "the paper's evaluation in one run: simulate, track with every tracker, write "
       "report.md and report.html",
       "",
       WithTrackerFlags(
           {{"suite", "NAME", "paper (the only suite so far)", "paper"},
            {"out", "DIR", "report folder", ""},
            {"quick", "",
             "one short recording per condition, the shipped models only (a few minutes)", ""},
            {"methods", "A,B", "comma-separated trackers (default: all registered)", ""},
            {"data", "DIR", "the public datasets for the real-data section", "../shared/data"},
            {"no-training", "", "full suite without training the ablation and training-size models",
             ""},
            {"seed", "S", "first simulation seed", "1000"}}),
       RunExperiment},
      {"calibrate",
       "fit the simulator's UWB channel model to the real DW1000 data",
       "",
       {{"data", "DIR", "real datasets folder", "../shared/data"},
        {"base", "FILE", "model whose materials are kept", "config/sim/uwb_model.yaml"},
        {"out", "FILE", "where to write the fitted model", ""}},
       RunCalibrate},
      {"import",
       "convert a public UWB dataset run into a rovar recording (and baselines/NAME/ with the "
       "dataset's own estimates, where it has them)",
       "",
       {{"dataset", "KIND", "rcv | lias | cucudasluv | librsf | ntuviral | isas", ""},
        {"src", "DIR", "the dataset folder, or the datasets root holding it", "../shared/data"},
        {"run", "NAME",
         "rcv: sequenceN; lias: fast | mid; cucudasluv: LOS/Trajectory_A/Case_1; librsf: (none); "
         "ntuviral: eee_01 .. tnp_03 (default eee_01); isas: ISAS-Walk1 (the default)",
         ""},
        {"out", "DIR", "recording folder to write (new or empty)", ""},
        kForceFlag},
       RunImport},
      {"nlos-benchmark",
       "NLoS identification on the real DW1000 diagnostics: rule vs classifiers",
       "",
       {{"data", "DIR", "the JaronFontaine dataset folder",
         "../shared/data/"
         "JaronFontaine+UWB-dataset-from-an-office-industrial-and-university-environment"},
        {"rule-db", "DB", "threshold of the rx - fp rule", "6"}},
       RunNlosBenchmark},
      {"train-selector",
       "train the anchor selector (classifier chain) on recordings with GT",
       "",
       {{"data", "DIR...", "recording folders with gt.csv (several: repeat or list)", ""},
        {"out", "FILE", "model file to write", ""},
        {"k", "K", "anchors to select", "3"},
        {"model", "M", "svm | logreg | rtrees | auto", "auto"},
        {"seed", "S", "random seed", "42"},
        {"map", "ENV",
         "add ray-cast wall counts through this environment YAML (auto: each recording's)", ""}},
       RunTrainSelector},
      {"rf-report",
       "the RF module's measurements: real-data multilateration, the paper's Figs. 4, 7-8",
       "",
       {{"data", "DIR", "real datasets folder", "../shared/data"},
        {"quick", "", "fewer, shorter runs (seconds instead of ~2 minutes)", ""},
        {"seed", "S", "simulation seed", "1"},
        {"csv", "FILE", "also write the rows as CSV", ""}},
       RunRfReport},
      {"import-vo",
       "convert an external VO/SLAM TUM trajectory (ORB-SLAM3, ...) into a planar vo.csv",
       "",
       {{"tum", "FILE", "TUM trajectory `t x y z qx qy qz qw` of the VO", ""},
        {"kitti", "FILE", "or a KITTI poses file (3x4 row-major per line), with --times", ""},
        {"times", "FILE", "the KITTI poses' times, one time in seconds per line", ""},
        {"keypoints", "FILE",
         "`t keypoints` per line, matched by nearest time (default: a constant 570)", ""},
        {"keypoints-max-dt", "S", "largest time difference of a keypoints match, seconds", "0.01"},
        {"convention", "C",
         "camera (OpenCV optical: z forward, x right, y down; ORB-SLAM) | body (x forward, y "
         "left, z up)",
         "camera"},
        {"drop-repeated-times", "", "drop (and list) TUM rows that repeat the previous time", ""},
        {"agent", "A", "agent id of the samples", ""},
        {"out", "DIR", "folder to write DIR/vo.csv into (other files are left alone)", ""}},
       RunImportVo},
      {"vo-drift",
       "VO drift against GT (evo's RPE per metre, heading drift per minute): the real "
       "estimators, one pair of files, or a recording",
       "",
       {{"evo", "DIR", "measure every estimator of evo's test data (per-case settings)",
         "../shared/data/MichaelGrupp+evo/test/data"},
        {"est", "FILE", "one estimate (with --gt)", ""},
        {"est-format", "F", "tum | kitti", "tum"},
        {"gt", "FILE", "its ground truth", ""},
        {"gt-format", "F", "tum | kitti | euroc", "tum"},
        {"times", "FILE", "KITTI times file (one time in seconds per line)", ""},
        {"recording", "DIR", "a recording's planar vo.csv against its gt.csv", ""},
        {"align", "A", "none | sim3 (scale-free monocular estimates)", "none"},
        {"up", "AXIS", "the GT world's up axis (+z; KITTI: -y)", "+z"},
        {"max-time-diff", "S", "association tolerance, seconds (evo --t_max_diff)", "0.01"},
        {"delta", "M", "RPE pair spacing along the estimate's path, metres", "1"},
        {"all-pairs", "", "every start pose instead of consecutive pairs (evo --all_pairs)", ""},
        {"window", "S", "heading drift window, seconds", "60"},
        {"drop-repeated-times", "", "drop (and list) TUM rows that repeat the previous time", ""}},
       RunVoDrift},
      {"vo-report",
       "the VO module's measurements: the ORB front end on rendered frames vs the formula "
       "model (keypoints bright / dim, tracking, ATE, walking / running), and the formula's "
       "keypoint curve fitted to the rendered one",
       "",
       {{"quick", "", "one case instead of four (~30 s instead of ~3 minutes)", ""},
        {"seed", "S", "simulation seed", "1"},
        {"orb-features", "N", "ORB feature budget of the front end (the paper's Fig. 5: 1500)",
         "1500"},
        {"uwb-model", "FILE", "UWB channel model", "config/sim/uwb_model.yaml"},
        {"vo-model", "FILE", "VO model (the fit starts from it)", "config/sim/vo_model.yaml"},
        {"render-model", "FILE", "the renderer's camera and scene parameters",
         "config/sim/camera_render.yaml"},
        {"fit-out", "FILE", "write the VO model with the fitted keypoint curve here", ""}},
       RunVoReport},
      {"train",
       "train the learned fusion (FusionNet) on recordings with GT and write the model file",
       "",
       {{"model", "M", "rovar (FusionNet) | bb (BlackBoxNet: raw inputs, every anchor)", "rovar"},
        {"data", "DIR...",
         "training recordings with gt.csv (default: simulated in the trained environments)", ""},
        {"out", "FILE", "model file to write (e.g. data/models/fusion_net.pt)", ""},
        {"selector", "FILE", "rovar: anchor selector for F_r's anchors; none: all anchors",
         kShippedAnchorSelector},
        {"anchor-slots", "K", "anchors in F_r", "4"},
        {"no-cross-attention", "", "ablation: concatenate the encodings, no masks", ""},
        {"attention-supervision", "W",
         "weight of the masks' reliability targets (0: masks from the position loss alone)", "1"},
        {"epochs", "N", "most training epochs (early stopping on validation ATE)", "60"},
        {"patience", "N", "epochs without a better validation ATE before stopping", "8"},
        {"sequence-length", "N", "nodes per training chunk", "64"},
        {"rounds", "N", "simulated set: rounds of every case (seeds)", "2"},
        {"fraction", "F", "train on this share of the training recordings (0, 1]", "1"},
        {"seed", "S", "simulation, split and training seed", "1"},
        {"quick", "", "a small set and 5 epochs (a smoke test)", ""}},
       RunTrain},
      {"attention",
       "FusionNet's attention weights a_rf, a_vo over a recording: bright, dim and NLoS "
       "segments (the paper's Fig. 8)",
       "",
       {{"data", "DIR", "recording (simulated: uwb_truth.csv and lighting zones mark the segments)",
         ""},
        kNetFlag,
        {"selector", "FILE", "anchor selector, as the model was trained; none: all anchors",
         kShippedAnchorSelector},
        {"csv", "FILE", "also write t,agent,a_rf,a_vo,dim,nlos_share,q_rf,q_vo per node", ""}},
       RunAttention},
      {"tune-ekf",
       "tune the EKF baseline's process and measurement noise on training recordings",
       "",
       {{"data", "DIR,...",
         "training recordings with gt.csv (default: simulated in the trained environments)", ""},
        {"out", "FILE", "write the tuned settings here (e.g. config/trackers/ekf.yaml)", ""},
        {"update", "U",
         "ranges | fix: the EKF update mode to tune; both: tune each, keep the better", "both"},
        {"from", "FILE", "start from these EKF settings (default: the built-in ones)", ""},
        {"seed", "S", "simulation seed", "1"},
        {"quick", "", "one search round over fewer values (and one short simulated recording)",
         ""}},
       RunTuneEkf},
      {"stream",
       "rovar-graph online on live streams: measurement lines on stdin (uwb,t,agent,anchor,range"
       "[,cir_power,preamble_count,rx_power,fp_power] | vo,t,agent,x,y,yaw,keypoints[,z] | "
       "imu,t,agent,ax,ay,az,gx,gy,gz | peer,t,agent,peer,range with --joint; t in seconds), one "
       "estimate line per update on "
       "stdout (t,agent,x,y,yaw,cov_xx,cov_xy,cov_yy); a bad line is reported on stderr and "
       "skipped",
       "< LINES",
       {kGraphConfigFlag,
        {"anchors", "FILE", "anchors.csv (anchor,x,y,z) of the UWB anchors (required)", ""},
        {"meta", "FILE", "meta.yaml: tag height, lever arm, PRF, agents", ""},
        {"agents", "A,B", "the agents (default: meta.yaml's; needed with a tag mount)", ""},
        kSelectorFlag,
        {"map", "ENV", "environment YAML whose walls the selector's ray casts use", ""},
        {"vo-wait", "S", "how long a node waits for its agent's VO and IMU, measurement seconds",
         "0.25"},
        {"max-ahead", "S",
         "a measurement more than S seconds ahead of the clock is rejected (5 in a row that "
         "far ahead: the clock jumps)",
         "10"},
        {"max-agents", "N", "agents tracked at most (a further agent's lines are rejected)", "64"},
        {"max-line", "BYTES", "longest input line; a longer one is skipped", "4096"},
        {"joint", "", "one window for all agents (needed for peer lines); default: one each", ""}},
       RunStream},
      {"version", "print the version and what this build includes", "", {}, RunVersion},
  };
  return commands;
}

}  // namespace rovar::app
