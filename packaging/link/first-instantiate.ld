/* The code the first fmi2Instantiate / fmi3InstantiateCoSimulation and FreeInstance after a
 * load run, placed together at the start of the executable segment, beside .init (which the
 * loader runs, and so pages in, during dlopen).
 *
 * Why: each first touch of a code page after a load is a page fault (the kernel maps up to
 * 64 KiB around it). Linked in input order, the ~25 KiB that instantiation runs lay across
 * ~12 such windows of a 1 MiB text, and the faults were most of the first instantiate's
 * cost (4-6 us each on a VM; 45-70 us in all). Packaging passes this script to the linux64
 * link (`-T`, augmenting the default layout through INSERT);
 * tests/test_binaries.py::test_first_instantiate_runs_code_laid_out_together checks every
 * shipped linux64 library for it, page by page (tests/first_touch.c).
 *
 * Patterns name input sections (`.text.<mangled symbol>`, one per function) without the
 * hashes that change with the compiler: legacy `_ZN...17h<hash>E`, v0 `Cs<hash>_` crate
 * disambiguators. Cold functions sit in `.text.unlikely.<symbol>`. A pattern that matches
 * nothing is harmless; a function the path starts to call and no pattern names fails that
 * test with its page. */
SECTIONS
{
  .text.first_instantiate : {
    /* the exported entry points */
    *(.text.fmi2Instantiate .text.fmi2FreeInstance)
    *(.text.fmi3InstantiateCoSimulation .text.fmi3FreeInstance)
    /* fmi_cs: the two ABIs' instantiate and free, the shared entry, the model table */
    *(.text._ZN6fmi_cs4fmi211instantiate17h* .text._ZN6fmi_cs4fmi213free_instance17h*)
    *(.text._ZN6fmi_cs4fmi325instantiate_co_simulation17h* .text._ZN6fmi_cs4fmi313free_instance17h*)
    *(.text._ZN6fmi_cs3abi17instantiate_entry17h* .text._ZN6fmi_cs3abi13free_instance17h*)
    *(.text._ZN6fmi_cs3abi8catching17h* .text._ZN6fmi_cs3abi6create17h*)
    *(.text._ZN6fmi_cs3abi5Entry4guid17h* .text._ZN6fmi_cs3abi5Entry19instantiation_token17h*)
    *(.text._ZN6fmi_cs8resource14parse_location17h* .text._ZN6fmi_cs6logger11to_c_string17h*)
    /* every model's instance: construction and drop */
    *(.text._ZN6fmi_cs8instance17Instance$LT$M$GT$3new17h*)
    *(.text._ZN4core3ptr*drop_in_place$LT$fmi_cs..instance..Instance$LT$*)
    *(.text._ZN66_$LT$fmu_plant..plant..Plant$u20$as$u20$core..default..Default$GT$7default17h*)
    *(.text._ZN4core5array75_$LT$impl$u20$core..default..Default$u20$for$u20$$u5b$T$u3b$$u20$8$u5d$$GT$7default17h*)
    /* the collections construction builds (tables of getters, slots, inputs) */
    *(.text._ZN98_$LT$alloc..vec..Vec$LT$T$GT$$u20$as$u20$alloc..vec..spec_from_iter..SpecFromIter$LT$T$C$I$GT$$GT$9from_iter17h*)
    *(.text._ZN5alloc5boxed4iter117_$LT$impl$u20$core..iter..traits..collect..FromIterator$LT$I$GT$$u20$for$u20$alloc..boxed..Box$LT$$u5b$I$u5d$$GT$$GT$9from_iter17h*)
    *(.text._ZN5alloc7raw_vec20RawVecInner$LT$A$GT$11finish_grow17h* .text.unlikely._ZN5alloc7raw_vec20RawVecInner$LT$A$GT$11finish_grow17h*)
    *(.text._ZN5alloc7raw_vec20RawVecInner$LT$A$GT$7reserve21do_reserve_and_handle17h* .text.unlikely._ZN5alloc7raw_vec20RawVecInner$LT$A$GT$7reserve21do_reserve_and_handle17h*)
    *(.text._ZN5alloc3str21_$LT$impl$u20$str$GT$7replace17h*)
    *(.text._ZN44_$LT$$RF$T$u20$as$u20$core..fmt..Display$GT$3fmt17h*)
    /* std, v0-mangled: allocation, C strings, UTF-8 checks, the formatting of a path */
    *(.text._RNvCs*_7___rustc*___rdl_alloc .text._RNvCs*_7___rustc*___rdl_alloc_zeroed)
    *(.text._RNvCs*_7___rustc*___rdl_realloc .text._RNvCs*_7___rustc*___rdl_dealloc)
    *(.text._RNvCs*_7___rustc*___rust_alloc .text._RNvCs*_7___rustc*___rust_alloc_zeroed)
    *(.text._RNvCs*_7___rustc*___rust_realloc .text._RNvCs*_7___rustc*___rust_dealloc)
    *(.text._RNvCs*_7___rustc35___rust_no_alloc_shim_is_unstable_v2)
    *(.text._RINvNvMs2_NtCs*_5alloc7raw_vecINtB8_11RawVecInnerpE7reserve21do_reserve_and_handle* .text.unlikely._RINvNvMs2_NtCs*_5alloc7raw_vecINtB8_11RawVecInnerpE7reserve21do_reserve_and_handle*)
    *(.text._RNvMs4_NtCs*_5alloc7raw_vecNtB5_11RawVecInner11finish_grow* .text.unlikely._RNvMs4_NtCs*_5alloc7raw_vecNtB5_11RawVecInner11finish_grow*)
    *(.text._RNvMs3_NtNtCs*_4core3ffi5c_strNtB5_4CStr6to_str)
    *(.text._RNvMs_NtNtCs*_5alloc3ffi5c_strNtB4_7CString19__from_vec_unchecked)
    *(.text._RNvNtNtCs*_4core3str8converts9from_utf8)
    *(.text._RNvNvNtCs*_5alloc3fmt6format12format_inner .text._RNvNtCs*_4core3fmt5write)
    *(.text._RNvMsa_NtCs*_4core3fmtNtB5_9Formatter3pad .text._RNvXsi_NtCs*_4core3fmteNtB5_7Display3fmt)
    *(.text._RNvXsZ_NtCs*_5alloc6stringNtB5_6StringNtNtCs*_4core3fmt5Write9write_str)
  }
}
INSERT BEFORE .text;
