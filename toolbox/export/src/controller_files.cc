#include "kinetune/toolbox/export/controller_files.h"

#include <cfloat>
#include <cmath>
#include <numbers>

#include "kinetune/toolbox/export/control_law_code.h"
#include "kinetune/toolbox/export/horizon_code.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/io/version.h"

namespace kinetune::toolbox {

namespace {

using models::ControllerSignal;

bool Reads(const ControlLawCode& law, ControllerSignal signal) {
  return law.reads[static_cast<int>(signal)];
}
bool KeepsPreviousError(const ControlLawCode& law) {
  return Reads(law, ControllerSignal::kPreviousErrorX) ||
         Reads(law, ControllerSignal::kPreviousErrorY) ||
         Reads(law, ControllerSignal::kPreviousErrorTheta);
}
bool KeepsPreviousWheels(const ControlLawCode& law) {
  return Reads(law, ControllerSignal::kPreviousWheelRight) ||
         Reads(law, ControllerSignal::kPreviousWheelLeft);
}
// A controller that previews the reference takes its twist PreviewSteps() periods later as two
// more parameters of the step, and the error to that sample (kt_tracking_error of it) as three
// more; the others keep the step's plain signature.
bool ReadsPreview(const ControlLawCode& law) {
  return Reads(law, ControllerSignal::kReferenceSpeedAhead) ||
         Reads(law, ControllerSignal::kReferenceTurnRateAhead);
}
bool ReadsErrorAhead(const ControlLawCode& law) {
  return Reads(law, ControllerSignal::kErrorAheadX) ||
         Reads(law, ControllerSignal::kErrorAheadY) ||
         Reads(law, ControllerSignal::kErrorAheadTheta);
}
int PreviewStepsOf(const CaseConfig& config) {
  return config.controller.PreviewSteps();
}
// The step's arguments after the state, as a caller writes them.
std::string StepArguments(const ControlLawCode& law) {
  return std::string("ex, ey, eth, v_ref, w_ref, ") +
         (ReadsPreview(law) ? "v_ref_ahead, w_ref_ahead, " : "") +
         (ReadsErrorAhead(law) ? "ex_ahead, ey_ahead, eth_ahead, " : "") + "&vr, &vl";
}

// "<math.h> alone", "<cmath> and <cstring>".
std::string Headers(const ControlLawCode& law, const CodeDialect& d) {
  std::string out = d.IsCpp() ? "<cmath>" : "<math.h>";
  if (!d.IsCpp() || law.headers.empty()) return out + " alone";
  for (const std::string& h : law.headers) out += " and " + h;
  return out;
}

std::string Includes(const ControlLawCode& law) {
  std::string out;
  for (const std::string& h : law.headers) out += "#include " + h + "\n";
  return out;
}

// The comment block that opens every file: what it is, where it came from, how to use it.
std::string HeaderComment(const std::string& file_name, const ExportSource& source,
                          const ControlLawCode& law, const CodeDialect& d) {
  const std::string language = d.IsCpp() ? "cpp" : "c";
  std::string out = "/*\n * " + file_name +
                    ": a kinematic controller for a differential-drive robot, designed with\n"
                    " * kinetune and exported by `kinetune export --language " +
                    language + " --precision " + d.RealType() + "` (kinetune " +
                    kinetune::kVersion + ").\n * " +
                    (d.IsCpp() ? "C++17, header-only, on " : "C99, on ") + Headers(law, d) +
                    "; nothing is allocated.\n * Regenerate it rather than edit it.\n"
                    " *\n * Where it came from:\n";
  for (const std::string& line : source.Provenance()) out += " *   " + CommentSafe(line) + "\n";
  out += " *\n * The controller:\n";
  for (const std::string& line : law.description) out += " *   " + CommentSafe(line) + "\n";
  out += " *   arithmetic: " + d.RealType() +
         (d.IsFloat()
              ? "\n"
              : "; operation for operation the toolbox's: compiled without FMA\n"
                " *   contraction (-ffp-contract=off), it gives kinetune's wheel speeds bit for\n"
                " *   bit (up to the libm's cos, sin and tanh)\n") +
         " *\n";
  const std::string ns = d.IsCpp() ? "kt::" : "";
  const std::string period = d.IsCpp() ? "kt::kControlPeriodS" : "KT_CONTROL_PERIOD_S";
  const std::string lead = d.IsCpp() ? "kt::kReferenceLeadSteps" : "KT_REFERENCE_LEAD_STEPS";
  const std::string radius = d.IsCpp() ? "kt::kWheelRadiusM" : "KT_WHEEL_RADIUS_M";
  const std::string step = d.IsCpp() ? "controller.Step(" + StepArguments(law) + ");"
                                     : "kt_controller_step(&state, " + StepArguments(law) + ");";
  const std::string preview = d.IsCpp() ? "kt::kPreviewSteps" : "KT_PREVIEW_STEPS";
  out +=
      " * Use: " + std::string(d.IsCpp() ? "a kt::Controller" : "kt_controller_reset(&state)") +
      ", then once every " + period +
      " seconds\n"
      " *   " +
      ns +
      "kt_tracking_error(x_ref, y_ref, theta_ref, x, y, theta, &ex, &ey, &eth);\n"
      " *   " +
      step +
      "\n"
      " * with the reference pose and twist " +
      lead +
      " periods ahead of the\n"
      " * measured pose (as in the design)" +
      (ReadsPreview(law) ? ", and v_ref_ahead, w_ref_ahead\n * the reference's twist " +
                               preview + " periods after that one (its last one near the end)"
                         : std::string()) +
      (ReadsErrorAhead(law)
           ? ";\n * ex_ahead, ey_ahead, eth_ahead: kt_tracking_error of the reference pose " +
                 preview + "\n * periods after the chased one (its last one near the end)"
           : std::string()) +
      ". vr, vl are the wheels' linear speeds (m/s); divided\n"
      " * by " +
      radius + " they are the wheels' angular speeds (rad/s).\n */\n";
  return out;
}

// The robot, the period and the reference lead the controller was designed for: macros in C,
// constants of namespace kt in C++.
std::string RobotConstants(const CaseConfig& config, const ControlLawCode& law,
                           const CodeDialect& d) {
  const CodeDialect doubles({ExportLanguage::kC, ExportPrecision::kDouble});
  struct Constant {
    const char* c_name;
    const char* cpp_type_and_name;
    std::string value;
    const char* comment;
  };
  const Constant constants[] = {
      {"KT_AXLE_LENGTH_M", "double kAxleLengthM", doubles.Real(config.robot.axle_length_m),
       "L: the distance between the wheels (m)"},
      {"KT_WHEEL_RADIUS_M", "double kWheelRadiusM", doubles.Real(config.robot.wheel_radius_m),
       "Ra (m): wheel rate (rad/s) = wheel speed / Ra"},
      {"KT_CONTROL_PERIOD_S", "double kControlPeriodS", doubles.Real(config.timing.dt_s),
       "dt: one control step every dt seconds"},
      {"KT_REFERENCE_LEAD_STEPS", "int kReferenceLeadSteps",
       std::to_string(config.timing.reference_lead),
       "the reference is taken this many periods ahead"},
      {"KT_PREVIEW_STEPS", "int kPreviewSteps", std::to_string(PreviewStepsOf(config)),
       "the reference sample the *_ahead inputs read: this many periods later"}};
  std::string out =
      "/* The robot, the control period and the reference lead it was designed for. */\n";
  for (const Constant& k : constants) {
    if (std::string(k.c_name) == "KT_PREVIEW_STEPS" && !ReadsPreview(law) &&
        !ReadsErrorAhead(law)) {
      continue;
    }
    out += d.IsCpp()
               ? "inline constexpr " + std::string(k.cpp_type_and_name) + " = " + k.value +
                     "; /* " + k.comment + " */\n"
               : "#define " + std::string(k.c_name) + " " + k.value + " /* " + k.comment + " */\n";
  }
  return out;
}

// C declares the typedef of the interface; in C++ the struct's name is a type already.
std::string StateStruct(const ControlLawCode& law, const CodeDialect& d) {
  std::string out =
      "/* What the controller keeps from one step to the next: plain data, nothing allocated.\n"
      "   One per robot; kt_controller_reset sets it up. */\n" +
      std::string(d.IsCpp() ? "" : "typedef struct kt_controller_state kt_controller_state;\n") +
      "struct kt_controller_state {\n"
      "  int started; /* 0 until the first step after kt_controller_reset */\n";
  if (KeepsPreviousError(law)) {
    out += "  kt_real ex_prev, ey_prev, eth_prev; /* the previous step's error (eq. 22) */\n";
  }
  if (KeepsPreviousWheels(law)) {
    out += "  kt_real vr_prev, vl_prev; /* the wheel speeds the previous step wrote (m/s) */\n";
  }
  return out + "};\n";
}

const char* const kResetComment =
    "/* Forgets the earlier steps: call it before the first step and whenever the robot\n"
    "   restarts. */\n";
std::string StepComment(const ControlLawCode& law, const CodeDialect& d) {
  return std::string(
             "/* One control step. ex, ey, eth: the tracking error in the robot frame (eq. 22, "
             "heading\n"
             "   wrapped to (-pi, pi]); v_ref, w_ref: the reference's feedforward twist (ignored "
             "by a network\n"
             "   that does not take them).") +
         (ReadsPreview(law) ? "\n   v_ref_ahead, w_ref_ahead: the twist of the reference sample " +
                                  std::string(d.IsCpp() ? "kPreviewSteps" : "KT_PREVIEW_STEPS") +
                                  " periods after\n   the one chased."
                            : std::string()) +
         (ReadsErrorAhead(law)
              ? "\n   ex_ahead, ey_ahead, eth_ahead: the tracking error (as ex, ey, eth) to the "
                "reference\n   sample the preview's periods after the one chased."
              : std::string()) +
         " Writes the wheel linear speeds (m/s). The state keeps what the\n"
         "   controller needs from earlier steps (previous errors, previous wheel speeds). */\n";
}
const char* const kErrorComment =
    "/* The tracking error in the robot frame (eq. 21-22) of the measured pose (x, y, theta)\n"
    "   against the reference pose (x_ref, y_ref, theta_ref): the difference reference - pose,\n"
    "   heading wrapped to (-pi, pi], rotated into the robot's frame. Metres and radians; the\n"
    "   headings need not be wrapped. */\n";

std::string Signature(const std::string& prefix, const std::string& name,
                      const std::vector<std::string>& parameters) {
  std::string out = prefix + "void " + name + "(";
  const std::string indent(out.size(), ' ');
  std::string line = out;
  out.clear();
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const std::string item = parameters[i] + (i + 1 < parameters.size() ? "," : ")");
    if (line.size() > indent.size() && line.size() + 1 + item.size() > 96) {
      out += line + "\n";
      line = indent;
    } else if (line.size() > indent.size() && line.back() == ',') {
      line += " ";
    }
    line += item;
  }
  return out + line;
}

const std::vector<std::string> kResetParameters = {"kt_controller_state *s"};
std::vector<std::string> StepParameters(const ControlLawCode& law) {
  std::vector<std::string> out = {"kt_controller_state *s", "double ex", "double ey",
                                  "double eth", "double v_ref", "double w_ref"};
  if (ReadsPreview(law)) out.insert(out.end(), {"double v_ref_ahead", "double w_ref_ahead"});
  if (ReadsErrorAhead(law)) {
    out.insert(out.end(), {"double ex_ahead", "double ey_ahead", "double eth_ahead"});
  }
  out.insert(out.end(), {"double *vr", "double *vl"});
  return out;
}
const std::vector<std::string> kErrorParameters = {
    "double x_ref", "double y_ref", "double theta_ref", "double x",   "double y",
    "double theta", "double *ex",   "double *ey",       "double *eth"};

// models/tracking_error.h's GlobalError and ToRobotFrame, in their order (after WrapAngle,
// WrapAngleCode).
constexpr const char* kTrackingError =
    R"(@comment@@signature@ {
  const kt_real c = @cos@(@theta@);
  const kt_real s = @sin@(@theta@);
  const kt_real gx = @x_ref@ - @x@;
  const kt_real gy = @y_ref@ - @y@;
  *ex = c * gx + s * gy;
  *ey = c * gy - s * gx;
  *eth = kt_wrap_angle(@theta_ref@ - @theta@);
}
)";

std::string TrackingErrorDefinitions(const CodeDialect& d) {
  CodeDialect::Values values = {
      {"pi", d.Real(std::numbers::pi)},
      {"two_pi", d.Real(2 * std::numbers::pi)},
      {"comment", kErrorComment},
      {"signature", Signature(d.Interface(), "kt_tracking_error", kErrorParameters)}};
  for (const char* name : {"x_ref", "y_ref", "theta_ref", "x", "y", "theta"}) {
    values.push_back({name, d.FromDouble(name)});
  }
  return d.Fill(WrapAngleCode("kt_wrap_angle") + "\n" + kTrackingError, values);
}

std::string ResetDefinition(const ControlLawCode& law, const CodeDialect& d) {
  std::string out = kResetComment;
  out +=
      Signature(d.Interface(), "kt_controller_reset", kResetParameters) + " {\n  s->started = 0;\n";
  if (KeepsPreviousError(law))
    out += "  s->ex_prev = @0@;\n  s->ey_prev = @0@;\n  s->eth_prev = @0@;\n";
  if (KeepsPreviousWheels(law)) out += "  s->vr_prev = @0@;\n  s->vl_prev = @0@;\n";
  return d.Fill(out + "}\n", {{"0", d.Real(0)}});
}

// The closed loop's order (models/closed_loop.h): at the first step the previous error is the
// current one and the previous wheel speeds are 0; after it, both are what this step saw and
// wrote.
constexpr const char* kFirstStep = R"(  if (!s->started) {
    /* The first step: its previous error is its own. */
    s->ex_prev = @ex@;
    s->ey_prev = @ey@;
    s->eth_prev = @eth@;
  }
)";

std::string StepDefinition(const ControlLawCode& law, const CodeDialect& d) {
  std::string out = StepComment(law, d);
  out += Signature(d.Interface(), "kt_controller_step", StepParameters(law)) +
         " {\n  kt_real right, left;\n";
  std::vector<std::pair<ControllerSignal, const char*>> parameters = {
      {ControllerSignal::kErrorX, "ex"},
      {ControllerSignal::kErrorY, "ey"},
      {ControllerSignal::kErrorTheta, "eth"},
      {ControllerSignal::kReferenceSpeed, "v_ref"},
      {ControllerSignal::kReferenceTurnRate, "w_ref"}};
  if (ReadsPreview(law)) {
    parameters.push_back({ControllerSignal::kReferenceSpeedAhead, "v_ref_ahead"});
    parameters.push_back({ControllerSignal::kReferenceTurnRateAhead, "w_ref_ahead"});
  }
  if (ReadsErrorAhead(law)) {
    parameters.push_back({ControllerSignal::kErrorAheadX, "ex_ahead"});
    parameters.push_back({ControllerSignal::kErrorAheadY, "ey_ahead"});
    parameters.push_back({ControllerSignal::kErrorAheadTheta, "eth_ahead"});
  }
  CodeDialect::Values values;
  for (const auto& [signal, name] : parameters) {
    values.push_back({name, d.FromDouble(name)});
    const bool is_error = signal == ControllerSignal::kErrorX ||
                          signal == ControllerSignal::kErrorY ||
                          signal == ControllerSignal::kErrorTheta;
    if (!Reads(law, signal) && !(is_error && KeepsPreviousError(law))) {
      out += "  (void)" + std::string(name) + "; /* not an input of this controller */\n";
    }
  }
  if (KeepsPreviousError(law)) out += d.Fill(kFirstStep, values);
  out += law.body + "  /* What the next step reads. */\n  s->started = 1;\n";
  if (KeepsPreviousError(law)) {
    out += d.Fill("  s->ex_prev = @ex@;\n  s->ey_prev = @ey@;\n  s->eth_prev = @eth@;\n", values);
  }
  if (KeepsPreviousWheels(law)) out += "  s->vr_prev = right;\n  s->vl_prev = left;\n";
  return out + "  *vr = right;\n  *vl = left;\n}\n";
}

std::string Definitions(const ControlLawCode& law, const CodeDialect& d) {
  return law.definitions + "\n" + TrackingErrorDefinitions(d) + "\n" + ResetDefinition(law, d) +
         "\n" + StepDefinition(law, d);
}

std::string RealTypedef(const CodeDialect& d) {
  return "/* The arithmetic the controller computes in (--precision " + d.RealType() +
         "). */\n"
         "typedef " +
         d.RealType() + " kt_real;\n";
}

std::vector<ExportedFile> CFiles(const ExportSource& source, const ControlLawCode& law,
                                 const CodeDialect& d) {
  const std::string header =
      HeaderComment("kt_controller.h", source, law, d) +
      "#ifndef KT_CONTROLLER_H\n#define KT_CONTROLLER_H\n\n"
      "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n" +
      RealTypedef(d) + "\n" + RobotConstants(source.config, law, d) + "\n" + StateStruct(law, d) +
      "\n" + kResetComment + Signature("", "kt_controller_reset", kResetParameters) + ";\n\n" +
      StepComment(law, d) + Signature("", "kt_controller_step", StepParameters(law)) + ";\n\n" +
      kErrorComment + Signature("", "kt_tracking_error", kErrorParameters) + ";\n\n" +
      "#ifdef __cplusplus\n}\n#endif\n\n#endif /* KT_CONTROLLER_H */\n";
  const std::string code =
      "/* kt_controller.c: the controller declared in kt_controller.h, whose "
      "comment says where it came\n   from. Exported by kinetune " +
      std::string(kinetune::kVersion) +
      "; regenerate it rather than edit it. */\n\n"
      "#include \"kt_controller.h\"\n\n#include <math.h>\n\n" +
      Definitions(law, d);
  return {{"kt_controller.h", header}, {"kt_controller.c", code}};
}

constexpr const char* kCppClass =
    R"(/* The controller with its state, for C++ callers: Step() once every kControlPeriodS
   seconds, Reset() when the robot restarts. Plain data: copyable, nothing allocated. */
class Controller {
 public:
  Controller() { Reset(); }
  /* kt_controller_reset. */
  void Reset() { kt::kt_controller_reset(&state_); }
  /* kt_controller_step: the wheel linear speeds (m/s) for the error ex, ey, eth (eq. 22)
     and the reference twist v_ref, w_ref. */
@step@
  const kt_controller_state &state() const { return state_; }

 private:
  kt_controller_state state_;
};
)";

std::string CppClass(const ControlLawCode& law, const CodeDialect& d) {
  std::vector<std::string> parameters = StepParameters(law);
  parameters.erase(parameters.begin());  // the class holds the state
  std::string arguments = "&state_, " + StepArguments(law);
  for (const char* out : {"&vr", "&vl"}) arguments.replace(arguments.find(out), 1, "");
  std::string call = "    kt::kt_controller_step(";
  const std::string indent(call.size(), ' ');
  std::string line = call;
  call.clear();
  std::size_t begin = 0;
  while (begin < arguments.size()) {
    const std::size_t comma = arguments.find(", ", begin);
    const std::string item = comma == std::string::npos ? arguments.substr(begin) + ");"
                                                        : arguments.substr(begin, comma - begin) +
                                                              ",";
    begin = comma == std::string::npos ? arguments.size() : comma + 2;
    if (line.size() > indent.size() && line.size() + 1 + item.size() > 96) {
      call += line + "\n";
      line = indent + item;
    } else {
      line += (line.size() > indent.size() ? " " : "") + item;
    }
  }
  const std::string step = Signature("  ", "Step", parameters) + " {\n" + call + line + "\n  }";
  return d.Fill(kCppClass, {{"step", step}});
}

std::vector<ExportedFile> CppFiles(const ExportSource& source, const ControlLawCode& law,
                                   const CodeDialect& d) {
  const std::string header = HeaderComment("kt_controller.hpp", source, law, d) +
                             "#ifndef KT_CONTROLLER_HPP\n#define KT_CONTROLLER_HPP\n\n"
                             "#include <cmath>\n" +
                             Includes(law) + "\nnamespace kt {\n\n" + RealTypedef(d) + "\n" +
                             RobotConstants(source.config, law, d) + "\n" + StateStruct(law, d) +
                             "\n" + Definitions(law, d) + "\n" + CppClass(law, d) +
                             "\n}  // namespace kt\n\n#endif  // KT_CONTROLLER_HPP\n";
  return {{"kt_controller.hpp", header}};
}

}  // namespace

std::vector<ExportedFile> ControllerFiles(const ExportSource& source,
                                          const ExportOptions& options) {
  const CodeDialect dialect(options);
  if (dialect.IsFloat()) {
    for (std::size_t k = 0; k < source.parameters.size(); ++k) {
      if (std::abs(source.parameters[k]) > FLT_MAX) {
        throw ConfigError(source.file + ": weights[" + std::to_string(k) +
                          "] = " + ShortestDecimal(source.parameters[k]) +
                          " does not fit a float; export with --precision double");
      }
    }
  }
  const ControlLawCode law = LawCodeFor(source.config, source.parameters, dialect);
  std::vector<ExportedFile> files = options.language == ExportLanguage::kCpp
                                        ? CppFiles(source, law, dialect)
                                        : CFiles(source, law, dialect);
  if (source.config.controller.receding_horizon.Enabled()) {
    for (ExportedFile& f : HorizonFiles(source, law, dialect)) files.push_back(std::move(f));
  }
  return files;
}

}  // namespace kinetune::toolbox
