//! A corpus codebook (Aristidou et al., Deep Motifs and Motion Signatures, SIGGRAPH Asia 2018:
//! motifs over a corpus, weighted by tf-idf): words of many clips on the skeleton-independent
//! landmark descriptor, one PCA, K = 100 k-means centroids, and every motif's document frequency.
//!
//! **Descriptors across rigs.** Every clip is described by the ten [`Landmark`]s (found by name
//! and chain geometry), in body heights, in the body's own facing frame, resampled to exactly
//! `words.analysis_fps` (so every word has the same number of frames, whatever the clip's rate).
//! A clip whose rig lacks a landmark (hand-only rigs) is rejected with
//! [`AnalysisError::CorpusClip`] naming its index; front ends can test clips first with
//! [`Landmarks::detect`] and leave such clips out. Clips without frames are skipped and not
//! counted.
//!
//! **tf-idf.** For a clip analysed with the codebook, each word takes the motif of its nearest
//! centroid; `tf_m = n_m,clip / n_clip`, `idf_m = ln(|corpus| / (1 + clips containing m))`. The
//! tf-idf weight `tf_m * idf_m` says how characteristic a motif is of the clip (it rises with
//! tf), which is the opposite of what uniqueness needs within the clip (a motif played once is
//! the one that cannot be shortened). So the clip-only rarity `-ln(n_m / n) = -ln(tf_m)` is
//! replaced by `max(idf_m, 0) * (-ln tf_m)`: rarity within the clip, scaled by how rare the motif
//! is across the corpus; motifs that (nearly) every corpus clip contains (`idf <= 0`: idle
//! stances, walking) get rarity 0. The timeline reports `tf`, `idf` and `tf * idf` per motif.

use mosum_motion::Motion;
use serde::{Deserialize, Serialize};

use crate::config::{DescriptorChoice, WordConfig};
use crate::error::{AnalysisError, config_error};
use crate::kmeans::{KMeansConfig, assign, kmeans};
use crate::landmarks::{Landmark, Landmarks};
use crate::matrix::Matrix;
use crate::pca::Pca;
use crate::words::{Prepared, describe, word_starts};

/// Version of the codebook file format.
pub const CODEBOOK_FORMAT: u32 = 1;

/// Settings of [`Codebook::learn`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CodebookConfig {
    /// Motion words (every clip is resampled to exactly `words.analysis_fps`).
    pub words: WordConfig,
    /// At most this many PCA dimensions (64).
    pub pca_dims: usize,
    /// Number of motifs (100; clamped to the number of words).
    pub num_motifs: usize,
    /// k-means settings.
    pub kmeans: KMeansConfig,
    /// Seed of k-means++.
    pub seed: u64,
}

impl Default for CodebookConfig {
    fn default() -> Self {
        CodebookConfig {
            words: WordConfig::default(),
            pca_dims: 64,
            num_motifs: 100,
            kmeans: KMeansConfig::default(),
            seed: 0x6D6F_7375_6D43,
        }
    }
}

impl CodebookConfig {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        self.words.validate()?;
        if self.pca_dims == 0 {
            return Err(config_error("pca_dims", "must be at least 1"));
        }
        if self.num_motifs == 0 {
            return Err(config_error("num_motifs", "must be at least 1"));
        }
        self.kmeans.validate()
    }
}

/// Words, PCA and motifs learned over a corpus, with document frequencies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Codebook {
    /// File format version ([`CODEBOOK_FORMAT`]).
    pub format: u32,
    /// Word settings; clips are resampled to exactly `words.analysis_fps`.
    pub words: WordConfig,
    /// Frames per word at `words.analysis_fps`.
    pub word_frames: usize,
    /// Frames between word starts.
    pub stride_frames: usize,
    /// The described joints, in descriptor order (the descriptor definition).
    pub landmarks: Vec<Landmark>,
    /// PCA of the descriptors (input dims = `ceil(word_frames / pose_step) * landmarks * 6`).
    pub pca: Pca,
    /// Motif centres in PCA space; (num_motifs, pca dims).
    pub centroids: Matrix,
    /// Per motif, how many corpus clips contain at least one of its words; (num_motifs,).
    pub document_frequency: Vec<u32>,
    /// Clips learned from (those with at least one frame).
    pub num_clips: usize,
    /// Words learned from.
    pub num_words: usize,
    /// Seed of k-means++.
    pub seed: u64,
}

/// The words of one clip: prepared clip, start frames, length and descriptors.
#[derive(Debug)]
pub(crate) struct ClipWords {
    pub(crate) prepared: Prepared,
    /// Start of every word, analysis frames.
    pub(crate) starts: Vec<usize>,
    /// Frames per word.
    pub(crate) length: usize,
    /// (starts.len(), descriptor dims).
    pub(crate) descriptors: Matrix,
}

impl ClipWords {
    /// Words of `motion`; with `exact_fps` the clip is resampled to that rate whenever it
    /// differs (codebooks), else only above `words.max_fps`.
    pub(crate) fn new(
        motion: &Motion,
        words: &WordConfig,
        choice: DescriptorChoice,
        exact_fps: Option<f64>,
    ) -> Result<ClipWords, AnalysisError> {
        let prepared = Prepared::new(motion, words, choice, exact_fps)?;
        let length = words.length_frames(prepared.fps);
        let starts = word_starts(prepared.num_frames, length, words.stride_frames(prepared.fps));
        let descriptors = describe(&prepared, &starts, length, words);
        Ok(ClipWords { prepared, starts, length, descriptors })
    }

    /// Words of `motion` as `codebook` defines them.
    pub(crate) fn for_codebook(
        motion: &Motion,
        codebook: &Codebook,
    ) -> Result<ClipWords, AnalysisError> {
        let words = ClipWords::new(
            motion,
            &codebook.words,
            DescriptorChoice::Landmarks,
            Some(codebook.words.analysis_fps),
        )?;
        if words.length != codebook.word_frames
            || words.descriptors.cols() != codebook.pca.input_dims()
        {
            return Err(AnalysisError::Codebook(format!(
                "words of {} frames and {} values do not fit the codebook's {} frames and {} values",
                words.length,
                words.descriptors.cols(),
                codebook.word_frames,
                codebook.pca.input_dims()
            )));
        }
        Ok(words)
    }
}

impl Codebook {
    /// Learns a codebook from `clips` (rules in the module docs).
    pub fn learn(clips: &[Motion], config: &CodebookConfig) -> Result<Codebook, AnalysisError> {
        config.validate()?;
        let fps = config.words.analysis_fps;
        let mut per_clip = Vec::new();
        for (index, motion) in clips.iter().enumerate() {
            if motion.num_frames() == 0 {
                continue;
            }
            let words =
                ClipWords::new(motion, &config.words, DescriptorChoice::Landmarks, Some(fps))
                    .map_err(|source| AnalysisError::CorpusClip {
                        index,
                        source: Box::new(source),
                    })?;
            per_clip.push(words.descriptors);
        }
        let num_words: usize = per_clip.iter().map(Matrix::rows).sum();
        let Some(first) = per_clip.first() else { return Err(AnalysisError::EmptyCorpus) };
        let dims = first.cols();
        let mut data = Vec::with_capacity(num_words * dims);
        for words in &per_clip {
            data.extend_from_slice(words.data());
        }
        let all = Matrix::new(num_words, dims, data)?;
        let pca = Pca::fit(&all, config.pca_dims)?;
        let projected = pca.project(&all)?;
        let result = kmeans(&projected, config.num_motifs, &config.kmeans, config.seed)?;
        let k = result.centroids.rows();
        let mut document_frequency = vec![0u32; k];
        let mut offset = 0;
        for words in &per_clip {
            let mut seen = vec![false; k];
            for &m in &result.assignments[offset..offset + words.rows()] {
                seen[m as usize] = true;
            }
            offset += words.rows();
            for (df, seen) in document_frequency.iter_mut().zip(seen) {
                *df += u32::from(seen);
            }
        }
        Ok(Codebook {
            format: CODEBOOK_FORMAT,
            words: config.words.clone(),
            word_frames: config.words.length_frames(fps),
            stride_frames: config.words.stride_frames(fps),
            landmarks: Landmark::ALL.to_vec(),
            pca,
            centroids: result.centroids,
            document_frequency,
            num_clips: per_clip.len(),
            num_words,
            seed: config.seed,
        })
    }

    /// Number of motifs.
    pub fn num_motifs(&self) -> usize {
        self.centroids.rows()
    }

    /// Inverse document frequency of motif `m`: `ln(num_clips / (1 + document_frequency[m]))`.
    pub fn idf(&self, m: usize) -> f64 {
        (self.num_clips as f64 / (1.0 + f64::from(self.document_frequency[m]))).ln()
    }

    /// The motif of every word of `motion` (nearest centroid); (num_words,).
    pub fn motifs_of(&self, motion: &Motion) -> Result<Vec<u32>, AnalysisError> {
        self.check()?;
        if motion.num_frames() == 0 {
            return Ok(Vec::new());
        }
        let words = ClipWords::for_codebook(motion, self)?;
        Ok(assign(&self.pca.project(&words.descriptors)?, &self.centroids).0)
    }

    /// Checks that the parts fit together (after deserializing).
    pub fn check(&self) -> Result<(), AnalysisError> {
        if self.format != CODEBOOK_FORMAT {
            return Err(AnalysisError::Codebook(format!(
                "format {} is not {CODEBOOK_FORMAT}",
                self.format
            )));
        }
        self.words.validate()?;
        self.pca.check()?;
        self.centroids.check("centroids")?;
        let fps = self.words.analysis_fps;
        let expected =
            self.words.length_frames(fps).div_ceil(self.words.pose_step) * self.landmarks.len() * 6;
        let problems = [
            (
                self.landmarks != Landmark::ALL,
                "the landmarks are not the ten of this version".to_string(),
            ),
            (
                self.word_frames != self.words.length_frames(fps),
                format!("word_frames {} disagrees with the word settings", self.word_frames),
            ),
            (
                self.pca.input_dims() != expected,
                format!("PCA input dims {} are not {expected}", self.pca.input_dims()),
            ),
            (
                self.centroids.cols() != self.pca.num_dims(),
                "centroids and PCA dims disagree".to_string(),
            ),
            (self.centroids.rows() == 0, "no centroids".to_string()),
            (
                self.document_frequency.len() != self.centroids.rows(),
                "one document frequency per motif needed".to_string(),
            ),
            (
                self.document_frequency.iter().any(|&d| d as usize > self.num_clips),
                "a document frequency exceeds the clip count".to_string(),
            ),
        ];
        match problems.into_iter().find(|(bad, _)| *bad) {
            Some((_, why)) => Err(AnalysisError::Codebook(why)),
            None => Ok(()),
        }
    }
}

/// Whether `motion`'s rig can join a codebook (it has all ten landmarks).
pub fn has_landmarks(motion: &Motion) -> bool {
    Landmarks::detect(motion).is_ok()
}
