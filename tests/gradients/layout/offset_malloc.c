// An LD_PRELOAD allocator for one test: every block it returns starts KINETUNE_MALLOC_OFFSET
// bytes (0, 16, 32 or 48) past a 64-byte boundary. glibc's malloc guarantees 16-byte
// alignment only, so this reproduces on demand the heap layouts that a run may meet by
// chance; ipopt_layout_check.cmake runs the same Ipopt design under each and asks for the
// same bits (the defect of validation/ERRATA.md section 1, item 16, fixed by
// solvers/ipopt/src/deterministic_blas.cc).
//
// Built on glibc's own __libc_memalign/__libc_free (no dlsym: it allocates itself). Each block
// is preceded by its base pointer and size, for free, realloc and malloc_usable_size.
#define _GNU_SOURCE
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

extern void* __libc_memalign(size_t alignment, size_t size);
extern void __libc_free(void* p);

struct Header {
  void* base;
  size_t size;
};

static size_t Offset(void) {
  static size_t offset = (size_t)-1;
  if (offset == (size_t)-1) {
    const char* text = getenv("KINETUNE_MALLOC_OFFSET");
    offset = text != NULL ? (size_t)strtoul(text, NULL, 10) % 64 / 16 * 16 : 0;
  }
  return offset;
}

// A block of `size` bytes aligned to `alignment` (>= 16), or to 64 plus the offset.
static void* Allocate(size_t size, size_t alignment) {
  const size_t shift = alignment > 16 ? 0 : Offset();
  if (alignment < 64) alignment = 64;
  if (size > SIZE_MAX - 2 * alignment - 64) {
    errno = ENOMEM;
    return NULL;
  }
  char* base = __libc_memalign(alignment, size + 2 * alignment + 64);
  if (base == NULL) {
    errno = ENOMEM;
    return NULL;
  }
  char* user = base + alignment + shift;  // room for the header below it
  struct Header* h = (struct Header*)user - 1;
  h->base = base;
  h->size = size;
  return user;
}

void* malloc(size_t size) { return Allocate(size, 16); }

void free(void* p) {
  if (p != NULL) __libc_free(((struct Header*)p - 1)->base);
}

void* calloc(size_t n, size_t size) {
  if (size != 0 && n > SIZE_MAX / size) {
    errno = ENOMEM;
    return NULL;
  }
  void* p = Allocate(n * size, 16);
  if (p != NULL) memset(p, 0, n * size);
  return p;
}

void* realloc(void* p, size_t size) {
  if (p == NULL) return malloc(size);
  if (size == 0) {
    free(p);
    return NULL;
  }
  void* q = malloc(size);
  if (q == NULL) return NULL;
  const size_t old = ((struct Header*)p - 1)->size;
  memcpy(q, p, old < size ? old : size);
  free(p);
  return q;
}

void* memalign(size_t alignment, size_t size) { return Allocate(size, alignment); }
void* aligned_alloc(size_t alignment, size_t size) { return Allocate(size, alignment); }
void* valloc(size_t size) { return Allocate(size, 4096); }
void* pvalloc(size_t size) { return Allocate((size + 4095) / 4096 * 4096, 4096); }

int posix_memalign(void** out, size_t alignment, size_t size) {
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = Allocate(size, alignment);
  if (p == NULL) return ENOMEM;
  *out = p;
  return 0;
}

size_t malloc_usable_size(void* p) { return p == NULL ? 0 : ((struct Header*)p - 1)->size; }
