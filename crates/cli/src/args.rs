//! Command-line arguments: what the user typed, before it is mapped onto the library's configs.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// mosum: change the duration of a BVH motion-capture clip without changing its speed.
#[derive(Debug, Parser)]
#[command(name = "mosum", version, about, long_about = None, propagate_version = true)]
pub(crate) struct Cli {
    /// Print only errors.
    #[arg(short, long, global = true)]
    pub(crate) quiet: bool,
    /// The command to run.
    #[command(subcommand)]
    pub(crate) command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Describe a clip: skeleton, frames, frame rate, channels, feet and contacts.
    Info(InfoArgs),
    /// Write the built-in procedural demo motion (and its ground-truth labels).
    Demo(DemoArgs),
    /// Retime a clip to an exact length.
    Fit(FitArgs),
    /// Find a clip's unique and common parts: motion words, motifs, a per-frame score.
    Analyze(AnalyzeArgs),
    /// Learn motion words and motifs over a folder of clips, for tf-idf weighting.
    Codebook(CodebookArgs),
    /// Measure a result against its source: coverage, faithfulness, feet, smoothness, speed, drift.
    Eval(EvalArgs),
    /// Draw clips as stick figures side by side: an animated GIF, or a PNG contact sheet.
    Render(RenderArgs),
    /// Run every method on one clip and print their metrics and wall times side by side.
    Compare(CompareArgs),
    /// Watch a clip and its results side by side in a web browser (a local viewer).
    View(ViewArgs),
    /// Train a learned model (InGAN-based, SinDDM-based, GANimator) on one clip, for `fit --model`.
    #[cfg(feature = "neural")]
    Train(TrainArgs),
    /// Train every learned model on clips and print their metrics beside patch and content.
    #[cfg(feature = "neural")]
    BenchModels(BenchModelsArgs),
}

/// Arguments of `mosum render`.
#[derive(Debug, Args)]
pub(crate) struct RenderArgs {
    /// The clips to draw side by side, in sync.
    #[arg(value_name = "INPUT")]
    pub(crate) inputs: Vec<PathBuf>,
    /// Also draw the built-in demo motion (first).
    #[arg(long)]
    pub(crate) demo: bool,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// The picture: `.gif` for an animation, `.png` for a contact sheet of evenly spaced frames.
    #[arg(short, long, value_name = "OUT.gif|OUT.png")]
    pub(crate) output: PathBuf,
    /// Frames per row of a contact sheet.
    #[arg(long, default_value_t = 8)]
    pub(crate) columns: usize,
    /// Replace an existing output file.
    #[arg(long)]
    pub(crate) force: bool,
}

/// Arguments of `mosum eval`.
#[derive(Debug, Args)]
pub(crate) struct EvalArgs {
    /// The source clip the result was made from.
    #[arg(value_name = "SOURCE")]
    pub(crate) source: PathBuf,
    /// The result to measure.
    #[arg(value_name = "RESULT")]
    pub(crate) result: PathBuf,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub(crate) json: bool,
    /// Compare at the source's own frame rate even above 40 fps (by default such clips are
    /// compared at 30 fps; slower: the window comparison grows with the square of the rate).
    #[arg(long)]
    pub(crate) own_rate: bool,
}

/// Arguments of `mosum analyze`.
#[derive(Debug, Args)]
pub(crate) struct AnalyzeArgs {
    #[command(flatten)]
    pub(crate) input: InputArgs,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// Write the timeline (scores, motifs, segments) as JSON.
    #[arg(short, long, value_name = "TIMELINE.json")]
    pub(crate) output: Option<PathBuf>,
    /// Draw the timeline as a PNG picture.
    #[arg(long, value_name = "TIMELINE.png")]
    pub(crate) plot: Option<PathBuf>,
    /// Weight motifs by tf-idf against this codebook (from `mosum codebook`).
    #[arg(long, value_name = "CODEBOOK.json")]
    pub(crate) codebook: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub(crate) force: bool,
    /// Seed of k-means.
    #[arg(long)]
    pub(crate) seed: Option<u64>,
}

/// Arguments of `mosum codebook`.
#[derive(Debug, Args)]
pub(crate) struct CodebookArgs {
    /// Folder of BVH clips (searched recursively).
    #[arg(value_name = "DIR")]
    pub(crate) folder: PathBuf,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// The codebook file to write.
    #[arg(short, long, value_name = "CODEBOOK.json")]
    pub(crate) output: PathBuf,
    /// Number of motifs.
    #[arg(long, default_value_t = 100)]
    pub(crate) motifs: usize,
    /// Replace an existing output file.
    #[arg(long)]
    pub(crate) force: bool,
}

/// Where the motion comes from: a BVH file or the built-in demo.
#[derive(Debug, Args)]
#[group(required = true, multiple = false)]
pub(crate) struct InputArgs {
    /// The input BVH file.
    #[arg(value_name = "INPUT")]
    pub(crate) input: Option<PathBuf>,
    /// Use the built-in procedural demo motion instead of a file.
    #[arg(long)]
    pub(crate) demo: bool,
}

/// Options for reading BVH files.
#[derive(Debug, Args)]
pub(crate) struct ReadArgs {
    /// Treat a `Frames:` count that differs from the data, or a truncated last line, as an error.
    #[arg(long)]
    pub(crate) strict: bool,
}

/// Arguments of `mosum info`.
#[derive(Debug, Args)]
pub(crate) struct InfoArgs {
    #[command(flatten)]
    pub(crate) input: InputArgs,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub(crate) json: bool,
}

/// Where outputs go.
#[derive(Debug, Args)]
pub(crate) struct OutputArgs {
    /// The output BVH file.
    #[arg(short, long, value_name = "OUT")]
    pub(crate) output: PathBuf,
    /// Replace an existing output file.
    #[arg(long)]
    pub(crate) force: bool,
}

/// Arguments of `mosum demo`.
#[derive(Debug, Args)]
pub(crate) struct DemoArgs {
    #[command(flatten)]
    pub(crate) output: OutputArgs,
    /// Also write the ground-truth segment labels as JSON.
    #[arg(long, value_name = "LABELS.json")]
    pub(crate) labels: Option<PathBuf>,
    /// Seed of the small variations between repeated moves.
    #[arg(long)]
    pub(crate) seed: Option<u64>,
}

/// How long the result must be (exactly one of these).
#[derive(Debug, Args)]
#[group(required = true, multiple = false)]
pub(crate) struct LengthArgs {
    /// Exact number of output frames, at the input's frame rate.
    #[arg(long, value_name = "N")]
    pub(crate) frames: Option<usize>,
    /// Output duration in seconds, rounded to whole frames.
    #[arg(long, value_name = "S")]
    pub(crate) seconds: Option<f64>,
    /// Output length as a multiple of the input's (0.5 halves it, 2 doubles it).
    #[arg(long, value_name = "X")]
    pub(crate) scale: Option<f64>,
}

/// The retiming methods the CLI offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum MethodArg {
    /// Content-aware: keep unique figures intact, cut or repeat only common material (default).
    Content,
    /// Remove or duplicate frames spread evenly (a baseline: changes the speed).
    Resample,
    /// Seam carving along time: remove or insert the lowest-energy frames (a baseline).
    Seam,
    /// Multi-scale patch synthesis (GenMM-style match and blend), then clean-up.
    Patch,
}

/// Nearest-patch search of `--method patch`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum SearchArg {
    /// Exact at small levels, a band around the expected source position beyond.
    Auto,
    /// Every source patch at every level (quadratic in the length).
    Exact,
    /// Only a band of source positions at every level (linear in the length).
    Band,
}

/// Settings of `--method patch` (defaults: GenMM's published parameters).
#[derive(Debug, Args)]
#[command(next_help_heading = "Patch synthesis (--method patch)")]
pub(crate) struct PatchArgs {
    /// Patch length in frames (at the synthesis rate of about 30 fps).
    #[arg(long, value_name = "FRAMES", default_value_t = 11)]
    pub(crate) patch_size: usize,
    /// Completeness weight alpha: smaller pushes every source patch to be used.
    #[arg(long, default_value_t = 0.01)]
    pub(crate) alpha: f32,
    /// Search-and-blend iterations per pyramid level.
    #[arg(long, default_value_t = 3)]
    pub(crate) iterations: usize,
    /// Length ratio between pyramid levels.
    #[arg(long, value_name = "RATIO", default_value_t = 0.75)]
    pub(crate) pyramid_ratio: f64,
    /// Nearest-patch search.
    #[arg(long, value_enum, default_value_t = SearchArg::Auto)]
    pub(crate) search: SearchArg,
    /// Band radius in frames, for `--search band` and the large levels of `--search auto`.
    #[arg(long, value_name = "FRAMES", default_value_t = 32)]
    pub(crate) band_radius: usize,
    /// Write K different variations from noisy initializations (OUT-1.bvh ... OUT-K.bvh;
    /// with K = 1, OUT itself). Without it the result keeps the order of the content.
    #[arg(long, value_name = "K")]
    pub(crate) variations: Option<usize>,
    /// Initialize by chunks of this many frames (at ~30 fps) played at their own speed, skipped
    /// or repeated to fit; 0 (the default): expansions start from a plan that loops material at
    /// good transition points and keeps the source's mean joint speed, summaries from GenMM's
    /// plain resample.
    #[arg(long, value_name = "FRAMES", default_value_t = 0)]
    pub(crate) chunk: usize,
    /// Start expansions from GenMM's plain resample too (it slows the coarse levels down, and the
    /// result tends to pick the calmer material).
    #[arg(long, conflicts_with = "chunk")]
    pub(crate) plain_init: bool,
    /// How much worse a source patch may be and still be taken to keep the motion advancing
    /// instead of freezing on one patch; 0 is GenMM's plain nearest patch.
    #[arg(long, default_value_t = mosum_synth::patch::PatchConfig::default().coherence)]
    pub(crate) coherence: f32,
    /// Noise of the noisy initializations, in standard deviations of each channel.
    #[arg(long, default_value_t = 2.0)]
    pub(crate) noise: f32,
    /// When the result's mean joint speed is further than this share from the input's, also
    /// make the alternatives (summaries: alpha 1, other starts, a speed-balanced plan without
    /// synthesis; expansions: 1 s chunks, the plan and the clip with one long loop; for an
    /// in-place clip still too slow, each of those turning round at the edge of its floor
    /// range) and keep the one nearest the input's speed (the report lists each); 0 turns the
    /// check off.
    #[arg(long, value_name = "SHARE", default_value_t = mosum_synth::patch::PatchConfig::default().speed_check)]
    pub(crate) speed_check: f64,
}

/// Arguments of `mosum fit`.
#[derive(Debug, Args)]
pub(crate) struct FitArgs {
    #[command(flatten)]
    pub(crate) input: InputArgs,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    #[command(flatten)]
    pub(crate) length: LengthArgs,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
    /// The retiming method.
    #[arg(long, value_enum, default_value_t = MethodArg::Content)]
    pub(crate) method: MethodArg,
    /// Write a JSON report of the run (config, seed, version, timings, figures).
    #[arg(long, value_name = "REPORT.json")]
    pub(crate) report: Option<PathBuf>,
    /// Seed of the method's randomness (reported; the same command gives the same output).
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// For a clip that travels (a walk): let a result longer than the input walk on in a
    /// straight line, as far as its pace takes it, instead of turning round where it would
    /// leave the input's floor range.
    #[arg(long)]
    pub(crate) walk_on: bool,
    #[command(flatten)]
    pub(crate) patch: PatchArgs,
    #[command(flatten)]
    pub(crate) content: ContentArgs,
    /// Retime with a trained model (from `mosum train`) instead of `--method`: the same
    /// pipeline as patch synthesis (about 30 fps inside, then the clean-up).
    #[cfg(feature = "neural")]
    #[arg(long, value_name = "MODEL.mosum")]
    pub(crate) model: Option<PathBuf>,
    /// With `--model`: start from the input resized to the length (keeps the order of the
    /// content) or from noise (a new arrangement); `--seed` seeds the noise.
    #[cfg(feature = "neural")]
    #[arg(long, value_enum, default_value_t = InitArg::Source, requires = "model")]
    pub(crate) init: InitArg,
}

/// Settings of `--method content` (the default).
#[derive(Debug, Args)]
#[command(next_help_heading = "Content-aware (--method content, the default)")]
pub(crate) struct ContentArgs {
    /// Always play this range intact: `A-B` in frames, or `As-Bs` in seconds. Repeatable.
    #[arg(long, value_name = "A-B")]
    pub(crate) keep: Vec<String>,
    /// Never play this range: `A-B` in frames, or `As-Bs` in seconds. Repeatable.
    #[arg(long, value_name = "A-B")]
    pub(crate) drop: Vec<String>,
    /// Weight motifs by tf-idf against this codebook (from `mosum codebook`).
    #[arg(long, value_name = "CODEBOOK.json")]
    pub(crate) codebook: Option<PathBuf>,
    /// Keep the plan's own blended seams instead of polishing them by patch matching (with
    /// --model: keep the model's raw output instead of matching it to the clip's patches).
    #[arg(long)]
    pub(crate) no_polish: bool,
    /// Protect only the analysis's unique segments, not also the most distinctive 1 s windows.
    #[arg(long)]
    pub(crate) unique_only: bool,
}

/// Arguments of `mosum compare`.
#[derive(Debug, Args)]
pub(crate) struct CompareArgs {
    #[command(flatten)]
    pub(crate) input: InputArgs,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    #[command(flatten)]
    pub(crate) length: LengthArgs,
    /// Seed of every method's randomness.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Print JSON (every metric of every method) instead of a table.
    #[arg(long)]
    pub(crate) json: bool,
    /// Also write each method's result into this folder, as `NAME-METHOD.bvh`.
    #[arg(short, long, value_name = "DIR")]
    pub(crate) output: Option<PathBuf>,
    /// Replace existing result files in the output folder.
    #[arg(long)]
    pub(crate) force: bool,
    #[command(flatten)]
    pub(crate) patch: PatchArgs,
    #[command(flatten)]
    pub(crate) content: ContentArgs,
    /// Also retime with this trained model (from `mosum train`; repeatable), sampled from the
    /// resized input with `--seed`.
    #[cfg(feature = "neural")]
    #[arg(long = "model", value_name = "MODEL.mosum")]
    pub(crate) models: Vec<PathBuf>,
}

/// Arguments of `mosum view`.
#[derive(Debug, Args)]
pub(crate) struct ViewArgs {
    /// The source clip.
    #[arg(value_name = "SOURCE", required_unless_present = "demo")]
    pub(crate) source: Option<PathBuf>,
    /// Results made from the source, shown beside it.
    #[arg(value_name = "RESULT")]
    pub(crate) results: Vec<PathBuf>,
    /// Use the built-in demo motion as the source (then every positional argument is a result).
    #[arg(long)]
    pub(crate) demo: bool,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// The JSON report of `mosum fit --report`: shows which source frames each result frame
    /// came from.
    #[arg(long, value_name = "REPORT.json")]
    pub(crate) report: Option<PathBuf>,
    /// Port on 127.0.0.1 to listen on; 0 picks a free one.
    #[arg(long, default_value_t = 8017)]
    pub(crate) port: u16,
    /// Open the page in a web browser.
    #[arg(long)]
    pub(crate) open: bool,
}

/// The learned models.
#[cfg(feature = "neural")]
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum ModelArg {
    /// InGAN-based: a generator conditioned on the target length, multi-scale discriminator.
    Ingan,
    /// SinDDM-based: multi-scale diffusion with blur and noise, a narrow denoiser.
    Sinddm,
    /// GANimator: a pyramid of small generators trained coarse to fine.
    Ganimator,
}

/// Where sampling a learned model starts.
#[cfg(feature = "neural")]
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum InitArg {
    /// The input rearranged to the target length at its own speed: it plays forward and jumps
    /// back (longer) or ahead (shorter) at its most similar windows.
    Source,
    /// Noise at the coarsest scale (a new arrangement of the content).
    Noise,
}

/// Arguments of `mosum train`.
#[cfg(feature = "neural")]
#[derive(Debug, Args)]
pub(crate) struct TrainArgs {
    #[command(flatten)]
    pub(crate) input: InputArgs,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// The model to train.
    #[arg(long, value_enum)]
    pub(crate) model: ModelArg,
    /// The model file to write (also rewritten at every checkpoint).
    #[arg(short, long, value_name = "MODEL.mosum")]
    pub(crate) output: PathBuf,
    /// Stop after this many minutes even if steps remain.
    #[arg(long, value_name = "M")]
    pub(crate) minutes: Option<f64>,
    /// Training steps (over all levels); the model's default otherwise.
    #[arg(long, value_name = "N")]
    pub(crate) steps: Option<usize>,
    /// Seed of the weights, crops and noise (reported).
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Write the model so far every this many steps (0: only at the end).
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub(crate) checkpoint_every: usize,
    /// The PNG of the loss curves (default: OUT's name with `-loss.png`).
    #[arg(long, value_name = "LOSS.png")]
    pub(crate) loss_plot: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub(crate) force: bool,
}

/// Arguments of `mosum bench-models`.
#[cfg(feature = "neural")]
#[derive(Debug, Args)]
pub(crate) struct BenchModelsArgs {
    /// The clips to train on (each resampled to 30 fps and cut to `--frames`).
    #[arg(value_name = "CLIP")]
    pub(crate) clips: Vec<PathBuf>,
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// Frames of each clip at 30 fps (the first ones).
    #[arg(long, default_value_t = 600)]
    pub(crate) frames: usize,
    /// The models, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [ModelArg::Ingan, ModelArg::Sinddm, ModelArg::Ganimator])]
    pub(crate) models: Vec<ModelArg>,
    /// Training steps per model (the model's default otherwise).
    #[arg(long, value_name = "N")]
    pub(crate) steps: Option<usize>,
    /// Time limit per model, minutes.
    #[arg(long, value_name = "M")]
    pub(crate) minutes: Option<f64>,
    /// Seed of training and sampling.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Where sampling starts.
    #[arg(long, value_enum, default_value_t = InitArg::Source)]
    pub(crate) init: InitArg,
}
