// The check of received datagrams in front of a Cyclone DDS 0.10 domain's UDP sockets
// (docs/reliability.md, "Malformed datagrams on the wire"). Cyclone DDS has no public hook before
// its receive path; its installed ddsi headers describe the domain's sockets, each read through
// the function pointer m_read_fn of its connection. This file, in C because those headers are not
// C++, puts a reader in front of that function: every datagram read is given to
// amsys_cyclone_datagram_refused() (the project's check, C++), and a refused one is returned as
// "nothing read", which Cyclone's receive threads take for a spurious wake-up.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_domaingv.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/ddsi_tran.h>
#include <string.h>

#include "cyclonedds_receive_check.h"

// The UDP transport's own read: the same function for every UDP socket of every domain.
static ddsi_tran_read_fn_t udp_read;

static ssize_t checked_read(ddsi_tran_conn_t conn, unsigned char* buf, size_t len,
                            bool allow_spurious, ddsi_locator_t* srcloc) {
  const ssize_t n = udp_read(conn, buf, len, allow_spurious, srcloc);
  if (n <= 0) return n;
  static const unsigned char no_address[16];
  if (amsys_cyclone_datagram_refused(buf, (size_t)n, srcloc ? srcloc->address : no_address,
                                     srcloc ? srcloc->port : 0u, srcloc ? srcloc->kind : 0)) {
    return 0;
  }
  return n;
}

// The domain of a participant: the type of a sample of the built-in participant topic carries
// it (every domain registers that type, and the participant itself is a sample of it).
static struct ddsi_domaingv* domain_of(dds_entity_t participant) {
  const dds_entity_t reader =
      dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, NULL, NULL);
  if (reader < 0) return NULL;
  struct ddsi_domaingv* gv = NULL;
  struct ddsi_serdata* sample = NULL;
  dds_sample_info_t info;
  if (dds_readcdr(reader, &sample, 1, &info, DDS_ANY_STATE) == 1 && sample != NULL) {
    gv = (struct ddsi_domaingv*)ddsrt_atomic_ldvoidp(&sample->type->gv);
    ddsi_serdata_unref(sample);
  }
  dds_delete(reader);
  return gv;
}

int amsys_cyclone_check_receive(dds_entity_t participant) {
  struct ddsi_domaingv* gv = domain_of(participant);
  if (gv == NULL) return -1;
  ddsi_tran_conn_t conns[] = {gv->disc_conn_mc, gv->data_conn_mc, gv->disc_conn_uc,
                              gv->data_conn_uc};
  int checked = 0;
  for (size_t i = 0; i < sizeof conns / sizeof conns[0]; ++i) {
    ddsi_tran_conn_t c = conns[i];
    if (c == NULL || c->m_factory == NULL || c->m_factory->m_typename == NULL ||
        strcmp(c->m_factory->m_typename, "udp") != 0) {
      continue;
    }
    ddsi_tran_read_fn_t now = __atomic_load_n(&c->m_read_fn, __ATOMIC_ACQUIRE);
    if (now == checked_read) {  // a socket listed twice, or a domain already checked
      ++checked;
      continue;
    }
    if (udp_read == NULL) udp_read = now;
    if (now != udp_read) continue;  // not the UDP read this file knows: left alone
    // The receive threads read the pointer at each datagram: from the next one on, checked.
    __atomic_store_n(&c->m_read_fn, checked_read, __ATOMIC_RELEASE);
    ++checked;
  }
  return checked;
}
