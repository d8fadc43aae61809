/* Links the installed C API and runs one step: exit 0 on a solved forward step by a library of
 * the header's major version. */
#include <iwander_cbmpc/cbmpc.h>
#include <stdio.h>
#include <stdlib.h>

int main(void) {
  cbmpc_settings settings;
  cbmpc_controller* controller = NULL;
  cbmpc_step_input input = {{20.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, NULL, 0};
  cbmpc_step_info info;
  char why[256];
  int ok;
  /* The SONAME carries the major version, so a loaded library has the header's (cbmpc.h). */
  if (atoi(cbmpc_version()) != CBMPC_VERSION_MAJOR) {
    printf("library %s, header major %d\n", cbmpc_version(), CBMPC_VERSION_MAJOR);
    return 1;
  }
  if (cbmpc_default_settings(&settings, sizeof settings) != CBMPC_OK) {
    printf("cbmpc_default_settings failed: library %s, header %d.%d.%d\n", cbmpc_version(),
           CBMPC_VERSION_MAJOR, CBMPC_VERSION_MINOR, CBMPC_VERSION_PATCH);
    return 1;
  }
  if (cbmpc_create(&settings, &controller, why, sizeof why) != CBMPC_OK) {
    printf("create failed: %s\n", why);
    return 1;
  }
  ok = cbmpc_step(controller, &input) == CBMPC_OK &&
       cbmpc_get_step_info(controller, &info) == CBMPC_OK &&
       info.outcome == CBMPC_OUTCOME_SOLVED && info.command[0] > 0.0;
  printf("consumer_c: cbmpc %s, vx %.4f m/s\n", cbmpc_version(), ok ? info.command[0] : -1.0);
  cbmpc_destroy(controller);
  return ok ? 0 : 1;
}
