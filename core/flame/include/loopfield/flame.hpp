// loopfield — a flame driven by velocity frames: what a loop looks like where the eye sees it.
//
// Heat and smoke are injected at an emitter every substep, carried by the frames' velocity
// (semi-Lagrangian, RK2 back-traces; the velocity is linear in time between frames, as the
// Sampler's), cool and fade. The flame is rendered by emission and absorption marched along a view
// axis: a blackbody colour from temperature, absorption (and a little ambient light scattered) by
// smoke, tone-mapped. Measured on the rendered frames: a velocity that jumps shows as a kink in the
// picture's motion, a loop that loses energy as a flame that dies down. docs/flame.md has the model.
//
// Deterministic: the same frames and options give the same bytes, whatever the thread count.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/grid.hpp"

namespace loopfield {

/// Where heat and smoke come from: a sphere, or an upright cylinder (a disc on a floor) when
/// `height` is positive. Values fall off as (1 - q^2)^2 from the core (q = 0) to the edge (q = 1).
struct FlameEmitter {
    glm::dvec3 centre{0.0};  ///< world units
    double radius = 0.0;     ///< world units, > 0
    double height = 0.0;     ///< world units; 0: a sphere

    /// Throws Error naming the field: a non-finite centre, a radius not finite and > 0, a negative height.
    void validate() const;
};

/// The flame's physics and its picture. Rates are per second of the frames' time (1 / fps a frame).
/// The picture's colour is a blackbody's, from 1000 K at ambient temperature to 2400 K at the core's,
/// its brightness the cube of the temperature.
struct FlameOptions {
    FlameEmitter emitter;
    double temperature = 1.0;  ///< at the emitter's core (dimensionless; 0 is ambient air, 1 a flame's core)
    double smoke = 1.0;        ///< smoke density at the emitter's core
    double cooling = 0.8;      ///< temperature decays as exp(-cooling t), 1/s
    double smoke_fade = 0.6;   ///< smoke decays as exp(-smoke_fade t), 1/s
    double max_cfl = 3.0;      ///< substeps keep the top speed below this many voxels a substep
    int substeps = 0;          ///< substeps a frame, the same for every frame (a change would show as a jerk);
                               ///< 0: from max_cfl and 1.5 x the top speed of the source's first frame

    int axis = 1;              ///< the view axis (0 x, 1 y, 2 z), orthographic; z is up in the picture (y when viewed along z)
    int min_height = 256;      ///< pixels: the picture is at least this high (whole pixels per voxel)
    double exposure = 4.0;     ///< light's scale: at 1 a column through the emitter's core at its temperature shows at 0.8 of white
    double smoke_opacity = 1.0;///< optical depth of a column of smoke 1 as long as the emitter's diameter
    double ambient = 0.04;     ///< light the smoke scatters towards the eye, as a share of that white

    int threads = 0;           ///< 0: all cores

    /// Throws Error naming the option and its value.
    void validate() const;
};

/// The substeps a frame that options.substeps stands for over `velocity`: itself when given, else
/// from max_cfl and 1.5 x the top speed of the first frame. Give several flames that are compared the
/// same count.
int flame_substeps(FrameSource& velocity, const FlameOptions& options);

/// The heat and smoke carried by the frames of one source: the loop (played forever, frame t is
/// frame t mod K) or the input (played once).
class Flame {
public:
    /// Starts with no heat or smoke at time 0. `velocity` must outlive the flame and is read in
    /// order, one frame ahead. Throws Error for bad options or a source of fewer than 2 frames.
    Flame(FrameSource& velocity, bool periodic, const FlameOptions& options);
    ~Flame();
    Flame(const Flame&) = delete;
    Flame& operator=(const Flame&) = delete;

    const Grid& grid() const;
    /// Frames advanced: the state is at time frame() / fps.
    int frame() const;
    /// False when the source is played once and frame() is its last frame.
    bool can_advance() const;
    /// One frame, with the velocity between frames frame() and frame() + 1. Throws Error when it
    /// cannot advance, or naming the frame the source would not give.
    void advance();
    /// Temperature and smoke at voxel centres, x fastest.
    const std::vector<float>& temperature() const;
    /// The voxels [first, second) outside which temperature and smoke are 0 (values below 1e-4 of the
    /// emitter's are dropped to 0, so the flame stays in a box that the work need not go beyond).
    std::pair<glm::ivec3, glm::ivec3> active_box() const;
    const std::vector<float>& smoke() const;
    const FlameOptions& options() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// A rendered frame: RGB display values in [0, 1] (sRGB), row-major, top row first.
struct FlameImage {
    int width = 0, height = 0;
    std::vector<float> rgb;
    /// Mean luminance of the display values (Rec. 709 weights): what the brightness measure averages.
    double brightness() const;
};

/// Emission and absorption marched along the view axis, one ray per voxel column, the picture
/// enlarged bilinearly to whole pixels per voxel.
class FlameRenderer {
public:
    /// For flames of `grid` with these options (the emitter sets the exposure's scale).
    FlameRenderer(const Grid& grid, const FlameOptions& options);
    int width() const { return width_; }
    int height() const { return height_; }
    int scale() const { return scale_; }  ///< pixels per voxel
    /// Throws Error if the flame is on another grid or has another temperature or emitter size.
    void render(const Flame& flame, FlameImage& image) const;
    /// The height above the grid's floor (world units) below which `share` of the flame's emitted
    /// light lies, summed over each z layer.
    double emission_height(const Flame& flame, double share = 0.9) const;
    /// The display colour of light `amount` (in units of the exposure's white) of a blackbody at
    /// `temperature`: for palettes and colour bars.
    std::array<float, 3> display_colour(double temperature, double amount) const;

private:
    Grid grid_;
    FlameOptions options_;
    int across_ = 0, up_ = 2;  // grid axes along the picture's width and height
    int scale_ = 1, width_ = 0, height_ = 0;
    double exposure_ = 1.0;    // light to the tone map's input
    double sigma_ = 0.0;       // absorption per world unit per unit smoke
    // Emission per world unit against temperature, linear between entries; a column of the emitter's
    // diameter at its core temperature gives light of luminance 1.
    std::vector<std::array<float, 3>> emission_;
    float emission_step_ = 1.0f;  // temperature per entry
    std::array<float, 3> emission(float temperature) const;
    void check(const Flame& flame) const;  // made for this renderer's grid and emission
};

// ---- Measures of what the eye sees ----

/// Every flame measure, in one list (the struct, the CLI's JSON and Python's FlameMetrics are made
/// from it). X(type, name, what it measures). A flame over the input's frames is the reference.
#define LOOPFIELD_FLAME_METRICS(X)                                                                                  \
    X(double, flame_jerk_prominence,                                                                                \
      "max_t RMS over pixels of I(t+1) - 2 I(t) + I(t-1), over the median of the same for the input-driven flame")  \
    X(int, flame_worst_frame, "the recorded frame t of that max")                                                   \
    X(double, flame_seam_jerk,                                                                                      \
      "the largest of the same RMS on the frames K-2 ... K+2 around each loop point, over that median (0 played once)") \
    X(double, flame_brightness_drift, "mean rendered brightness of the last recorded period over the first's")      \
    X(double, flame_height_drift,                                                                                   \
      "the height below which 90 % of the emission lies, mean of the last recorded period over the first's")        \
    X(double, flame_jerk_median, "the median over t of the same RMS, over the input-driven flame's")                \
    X(double, input_flame_jerk_median, "the prominence's denominator, in display units")

struct FlameMetrics {
#define LOOPFIELD_DECLARE_FLAME_METRIC(type, name, what) type name = 0;
    LOOPFIELD_FLAME_METRICS(LOOPFIELD_DECLARE_FLAME_METRIC)
#undef LOOPFIELD_DECLARE_FLAME_METRIC
};

/// Calls f(name, value, what) for each flame measure, in the list's order.
template <class F>
void for_each_flame_metric(const FlameMetrics& m, F&& f) {
#define LOOPFIELD_VISIT_FLAME_METRIC(type, name, what) f(#name, m.name, what);
    LOOPFIELD_FLAME_METRICS(LOOPFIELD_VISIT_FLAME_METRIC)
#undef LOOPFIELD_VISIT_FLAME_METRIC
}

/// The per-frame figures of one recorded flame, frame by frame.
class FlameRecord {
public:
    /// `period`: frames per period for the drifts and loop points (a loop's K), at least 1; `first`:
    /// the time (frames since the flame started) of the first frame to be recorded; `periodic`: a
    /// loop's flame (with loop points), not an input's played once.
    explicit FlameRecord(int period, int first = 0, bool periodic = true);
    void add(const FlameImage& image, double emission_height);
    int period() const { return period_; }
    int first() const { return first_; }
    bool periodic() const { return periodic_; }
    int frames() const { return int(brightness_.size()); }
    /// RMS over pixels and channels of I(t+1) - 2 I(t) + I(t-1), for t = 1 .. frames() - 2 (entry t - 1).
    const std::vector<double>& jerk() const { return jerk_; }
    /// The median of jerk() (0 when it is empty): the unit the measures divide by.
    double jerk_median() const;
    const std::vector<double>& brightness() const { return brightness_; }
    const std::vector<double>& height() const { return height_; }

private:
    int period_, first_;
    bool periodic_;
    std::vector<double> jerk_, brightness_, height_;
    FlameImage previous_, before_;
};

/// `flame` against the input-driven `reference`. The drifts compare the first and last `period`
/// frames of each record (half of it each, when it holds fewer than two periods). Throws Error
/// when a record has fewer than 3 frames.
FlameMetrics measure_flame(const FlameRecord& flame, const FlameRecord& reference);

// ---- A whole run ----

/// A flame's run: warm up, then record.
struct FlameRun {
    int warmup = 0;  ///< frames advanced before the first recorded frame
    int frames = 0;  ///< frames recorded (fewer when a source played once ends first)
};

/// Called for each recorded frame with its time (frames since the start) and picture.
using FlameFrameSink = std::function<void(int t, const FlameImage& image)>;

/// Advances a Flame over `velocity` for run.warmup frames, then renders and records run.frames
/// frames (a source played once stops at its last frame), passing each to `sink` if given.
/// `progress(done, total)` after each frame.
FlameRecord record_flame(FrameSource& velocity, bool periodic, const FlameOptions& options, const FlameRun& run,
                         int period, const FlameFrameSink& sink = {},
                         const std::function<void(int done, int total)>& progress = {});

/// The default emitter: a sphere at the flow line's first point, radius half a block side. The flow
/// line and block size are the bake's when `provenance_json` (an asset's) names them, else those
/// pick_flowline() finds over `loop`'s frames. Throws Error when the frames hold no motion.
FlameEmitter default_flame_emitter(FrameSource& loop, const std::string& provenance_json = {});

}  // namespace loopfield
