# Per-file ISA flags: only the kernels named *_avx2.cpp / *_avx512.cpp may use
# those instructions, and only after engine/isa.cpp has checked the CPU.
function(dome_apply_isa_flags sources)
  foreach(src ${sources})
    if(src MATCHES "_avx512\\.cpp$")
      set_source_files_properties(${src} PROPERTIES COMPILE_OPTIONS
        "-mavx512f;-mavx512bw;-mavx512dq;-mavx512vl;-mavx2;-mfma;-mf16c;-Wno-maybe-uninitialized")
    elseif(src MATCHES "_avx2\\.cpp$")
      set_source_files_properties(${src} PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-mf16c")
    endif()
  endforeach()
endfunction()
