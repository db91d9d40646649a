// Turns MuJoCo's fatal errors (mju_error) inside a physics step into an error code for the
// calling thread, instead of MuJoCo's default exit(1).
//
// MuJoCo expects an error handler not to return: it either exits or long-jumps out (the way
// MuJoCo's own Python bindings recover). Rust cannot call setjmp, so the jump target lives
// here, in C. Each thread keeps its own target: envs step in parallel and one env's error must
// only unwind that env's step. The mjData left behind is inconsistent (its stack marks are
// unbalanced) and must be reset with mj_resetData before it is stepped again.

#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mujoco.h>

static _Thread_local jmp_buf* active_target = NULL;
static _Thread_local char last_message[1024];

static void on_mujoco_error(const char* msg) {
  jmp_buf* target = active_target;
  if (target == NULL) {
    // Not inside a guarded call: keep MuJoCo's own behaviour.
    fprintf(stderr, "MuJoCo fatal error: %s\n", msg);
    exit(EXIT_FAILURE);
  }
  active_target = NULL;
  strncpy(last_message, msg, sizeof(last_message) - 1);
  last_message[sizeof(last_message) - 1] = '\0';
  longjmp(*target, 1);
}

void gaitforge_install_error_guard(void) { mju_user_error = on_mujoco_error; }

// Copies the message of this thread's last caught error into buf (NUL-terminated).
static void copy_message(char* buf, int cap) {
  if (buf != NULL && cap > 0) {
    strncpy(buf, last_message, (size_t)cap - 1);
    buf[cap - 1] = '\0';
  }
}

// mj_step nstep times; 0 on success, 1 if MuJoCo raised a fatal error (message in buf).
int gaitforge_step_guarded(const mjModel* m, mjData* d, int nstep, char* buf, int cap) {
  jmp_buf target;
  // volatile: survives the longjmp with a defined value.
  volatile int i = 0;
  if (setjmp(target) != 0) {
    copy_message(buf, cap);
    return 1;
  }
  active_target = &target;
  for (i = 0; i < nstep; i++) {
    mj_step(m, d);
  }
  active_target = NULL;
  return 0;
}

// mj_forward; 0 on success, 1 if MuJoCo raised a fatal error (message in buf).
int gaitforge_forward_guarded(const mjModel* m, mjData* d, char* buf, int cap) {
  jmp_buf target;
  if (setjmp(target) != 0) {
    copy_message(buf, cap);
    return 1;
  }
  active_target = &target;
  mj_forward(m, d);
  active_target = NULL;
  return 0;
}

// mjr_makeContext (it raises a fatal error when the current OpenGL context lacks what MuJoCo's
// renderer needs); 0 on success, 1 on a fatal error (message in buf).
int gaitforge_make_render_context_guarded(const mjModel* m, mjrContext* con, int fontscale,
                                          char* buf, int cap) {
  jmp_buf target;
  if (setjmp(target) != 0) {
    copy_message(buf, cap);
    return 1;
  }
  active_target = &target;
  mjr_makeContext(m, con, fontscale);
  active_target = NULL;
  return 0;
}
