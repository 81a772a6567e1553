// Start-up check of the undeclared PocketSphinx structures against what the public API reports.
#include "ps_internal.h"

#include <cstdlib>
#include <vector>

namespace persona::speech::internal {

bool check_layout(ps_decoder_t* ps, std::string& why) {
  auto* d = reinterpret_cast<ps_decoder_t_layout*>(ps);
  if (d->config != ps_get_config(ps) || d->lmath != ps_get_logmath(ps)) {
    why = "decoder: config/logmath fields do not match ps_get_config/ps_get_logmath";
    return false;
  }
  auto* a = reinterpret_cast<acmod_t*>(d->acmod);
  if (!a || a->config != ps_get_config(ps) || a->lmath != ps_get_logmath(ps) || a->fe != ps_get_fe(ps) ||
      a->fcb != ps_get_feat(ps)) {
    why = "acmod: config/lmath/fe/feat fields do not match the public accessors";
    return false;
  }
  // A tiny decode through the public API; the frame counter must agree.
  std::vector<int16_t> buf(4800);
  unsigned x = 12345;
  for (auto& s : buf) {
    x = x * 1103515245u + 12345u;
    s = static_cast<int16_t>(static_cast<int>((x >> 16) & 0x1ff) - 256);
  }
  if (ps_start_utt(ps) < 0 || ps_process_raw(ps, buf.data(), buf.size(), FALSE, TRUE) < 0 || ps_end_utt(ps) < 0) {
    why = "tiny public decode failed";
    return false;
  }
  if (a->output_frame + 1 != ps_get_n_frames(ps) || a->output_frame < 20 || a->state != kAcmodEnded ||
      a->n_feat_frame < 0 || a->n_feat_frame > a->n_feat_alloc) {
    why = "acmod: frame counters do not match ps_get_n_frames";
    return false;
  }
  // Alignment vectors: what add_word stores must read back through our structs.
  for (const auto& [word, phones] : {std::pair{"hello", "HH AH L OW"}, std::pair{"world", "W ER L D"}}) {
    char* have = ps_lookup_word(ps, word);
    if (have) std::free(have);
    else ps_add_word(ps, word, phones, FALSE);
  }
  const int32_t w1 = dict_wordid(d->dict, "hello"), w2 = dict_wordid(d->dict, "world");
  if (w1 < 0 || w2 < 0) {
    why = "dict_wordid does not find common words";
    return false;
  }
  ps_alignment_s* al = ps_alignment_init(d->d2p);
  if (!al) {
    why = "ps_alignment_init failed";
    return false;
  }
  bool ok = ps_alignment_add_word(al, w1, 7) == 1 && ps_alignment_add_word(al, w2, 5) == 2;
  auto* alv = reinterpret_cast<ps_alignment_t*>(al);
  ok = ok && alv->d2p == d->d2p && alv->word.n_ent == 2 && ps_alignment_n_words(al) == 2 &&
       alv->word.seq[0].id.wid == w1 && alv->word.seq[1].id.wid == w2 && alv->word.seq[0].duration == 7 &&
       alv->word.seq[1].start == 7 && alv->word.seq[1].duration == 5 && alv->word.seq[0].parent == kAlignmentNone;
  ok = ok && ps_alignment_populate(al) == 0;
  // "hello" = HH AH L OW, "world" = W ER L D: 8 phones, each with 3 emitting states here.
  ok = ok && ps_alignment_n_phones(al) == 8 && alv->sseq.n_ent == 8 && alv->state.n_ent == ps_alignment_n_states(al) &&
       alv->sseq.seq[0].parent == 0 && alv->sseq.seq[7].parent == 1 && alv->word.seq[0].child == 0 &&
       alv->word.seq[1].child == 4;
  if (!ok) {
    ps_alignment_free(al);
    why = "alignment vectors do not read back as written";
    return false;
  }
  // Transition matrices: one per phone's tmatid, as many emitting states as the phones have here.
  const auto* tm = static_cast<const tmat_t*>(a->tmat);
  ok = tm && tm->tp && tm->n_tmat > 0 && tm->n_state == ps_alignment_n_states(al) / 8;
  for (std::size_t i = 0; ok && i < alv->sseq.n_ent; ++i) ok = alv->sseq.seq[i].id.pid.tmatid < tm->n_tmat;
  ok = ok && tm->tp[alv->sseq.seq[0].id.pid.tmatid][0][0] < 255;
  ps_alignment_free(al);
  if (!ok) {
    why = "transition matrices do not match the alignment's phones";
    return false;
  }
  return true;
}

}  // namespace persona::speech::internal
