#pragma once
// PocketSphinx 0.8+5prealpha (Debian) exports its state-alignment machinery but installs no header
// for it. These declarations mirror upstream SVN r13216 (the source of that release); check_layout()
// verifies them against the public API at start-up, and callers use the public route when it fails.
#include <pocketsphinx.h>

#include <cstdint>
#include <string>

namespace persona::speech::internal {

extern "C" {
struct ps_alignment_s;
struct acmod_s;
struct dict_s;
struct dict2pid_s;

struct ps_alignment_entry_t {
  union {
    int32_t wid;
    struct {
      uint16_t ssid;
      uint16_t cipid;
      uint16_t tmatid;
    } pid;
    uint16_t senid;
  } id;
  int16_t start;     // frames; int16, hence the cap of ~327 s per alignment
  int16_t duration;
  int32_t score;
  uint16_t parent;
  uint16_t child;
};

struct ps_alignment_vector_t {
  ps_alignment_entry_t* seq;
  uint16_t n_ent, n_alloc;
};

struct ps_alignment_t {
  dict2pid_s* d2p;
  ps_alignment_vector_t word;
  ps_alignment_vector_t sseq;
  ps_alignment_vector_t state;
};

struct ps_alignment_iter_t;

// The acoustic model's transition matrices: tp[tmat][from][to], emitting states 0..n_state-1, the
// exit n_state; costs in senone-score units (255: impossible).
struct tmat_t {
  uint8_t*** tp;
  int16_t n_tmat;
  int16_t n_state;
};

struct ps_decoder_t_layout {
  cmd_ln_t* config;
  int refcount;
  acmod_s* acmod;
  dict_s* dict;
  dict2pid_s* d2p;
  logmath_t* lmath;
  void* searches;
  void* search;
};

struct acmod_t {
  cmd_ln_t* config;
  logmath_t* lmath;
  void* strings;
  fe_t* fe;
  feat_t* fcb;
  void* mdef;
  void* tmat;
  void* mgau;
  void* mllr;
  int16_t* senone_scores;
  void* senone_active_vec;
  uint8_t* senone_active;
  int senscr_frame;
  int n_senone_active;
  int log_zero;
  void* mfc_buf;
  void* feat_buf;
  void* rawfh;
  void* mfcfh;
  void* senfh;
  void* insenfh;
  long* framepos;
  int16_t* rawdata;
  int32_t rawdata_size;
  int32_t rawdata_pos;
  uint8_t state;
  uint8_t compallsen;
  uint8_t grow_feat;
  uint8_t insen_swap;
  int32_t utt_start_frame;
  int32_t output_frame;
  int32_t n_mfc_alloc;
  int32_t n_mfc_frame;
  int32_t mfc_outidx;
  int32_t n_feat_alloc;
  int32_t n_feat_frame;
  int32_t feat_outidx;
};

// Exported by libpocketsphinx.so.3.
ps_alignment_s* ps_alignment_init(dict2pid_s* d2p);
int ps_alignment_free(ps_alignment_s* al);
int ps_alignment_add_word(ps_alignment_s* al, int32_t wid, int duration);
int ps_alignment_populate(ps_alignment_s* al);
int ps_alignment_n_words(ps_alignment_s* al);
int ps_alignment_n_phones(ps_alignment_s* al);
int ps_alignment_n_states(ps_alignment_s* al);
int acmod_start_utt(acmod_s* acmod);
int acmod_end_utt(acmod_s* acmod);
int acmod_process_raw(acmod_s* acmod, const int16_t** inout_raw, size_t* inout_n_samps, int full_utt);
int acmod_advance(acmod_s* acmod);
void acmod_clear_active(acmod_s* acmod);
// Scores the active senones (senone_active_vec) of the current frame (inout_frame_idx null).
const int16_t* acmod_score(acmod_s* acmod, int* inout_frame_idx);
int32_t dict_wordid(dict_s* d, const char* word);
}

inline constexpr std::uint8_t kAcmodEnded = 3;
inline constexpr std::uint16_t kAlignmentNone = 0xffff;

// Whether the declarations above match the loaded library; `why` says what failed. Runs a tiny
// public decode on `ps`, which must have an active search and no utterance in progress.
bool check_layout(ps_decoder_t* ps, std::string& why);

}  // namespace persona::speech::internal
