/* errno for a single-threaded image. newlib's own __errno() lives in its reentrancy structure
   (impure_data, 1 KiB of .data that only the error numbers of libm's exp/log/sin/cos would use);
   defining __errno here keeps that structure out of the budget image. */
int* __errno(void);

int* __errno(void) {
  static int error_number;
  return &error_number;
}
