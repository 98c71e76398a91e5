! A Fortran host code that owns MPI (`use mpi`): it initialises MPI, splits MPI_COMM_WORLD into
! two groups and runs one cel3d simulation per group at the same time (a point blast in a gas
! cube, a different energy per group), each decomposed over its group's ranks through
! cel_sim_create_mpi with the group's INTEGER communicator handle. Every rank runs the same scene
! alone as well and checks that its box of the decomposed run holds the same bits, and the
! totals too. After cel_sim_destroy the host still uses MPI and frees its own communicator.
! Run with an even rank count (mpiexec -n 4: two groups of 2). Prints "rank r/n ok" per rank.
program fortran_mpi_host
  use, intrinsic :: iso_c_binding
  use mpi
  use cel3d
  implicit none
  integer, parameter :: n = 16
  integer :: ierr, provided, world_rank, world_size, group, comm, group_size, bad, any_bad
  integer(c_int32_t) :: rank, ranks
  integer(c_int64_t) :: off(3), cells(3)
  type(c_ptr) :: par, ser
  type(cel_summary) :: sp, ss
  real(c_double) :: energy
  real(c_double), allocatable :: mine(:, :, :), all(:, :, :)
  character(len=16), parameter :: fields(3) = [character(len=16) :: 'density', 'pressure', 'velocity_z']
  integer :: f

  call MPI_Init_thread(MPI_THREAD_SERIALIZED, provided, ierr)
  call MPI_Comm_rank(MPI_COMM_WORLD, world_rank, ierr)
  call MPI_Comm_size(MPI_COMM_WORLD, world_size, ierr)
  group = mod(world_rank, 2)
  call MPI_Comm_split(MPI_COMM_WORLD, group, world_rank, comm, ierr)
  call MPI_Comm_size(comm, group_size, ierr)
  energy = merge(0.05d0, 0.08d0, group == 0)
  bad = 0

  call check(cel_sim_create_mpi(c_null_ptr, int(comm, c_int32_t), par), 'cel_sim_create_mpi')
  call describe(par)
  call check(cel_sim_advance_to(par, 0.12d0, c_null_funptr, c_null_ptr), 'advance_to')
  call check(cel_sim_summary(par, sp), 'summary')
  call check(cel_sim_local_box(par, off, cells, rank, ranks), 'local_box')
  if (ranks /= group_size) bad = 1

  call check(cel_sim_create(ser, threads=1), 'cel_sim_create')
  call describe(ser)
  call check(cel_sim_advance_to(ser, 0.12d0, c_null_funptr, c_null_ptr), 'advance_to (alone)')
  call check(cel_sim_summary(ser, ss), 'summary (alone)')

  allocate(mine(cells(1), cells(2), cells(3)), all(n, n, n))
  do f = 1, size(fields)
     call check(cel_field_read(par, fields(f), mine), 'field_read (box)')
     call check(cel_field_read(ser, fields(f), all), 'field_read')
     ! bitwise: compare the bit patterns, not the values
     if (any(transfer(mine, 0_c_int64_t, size(mine)) /= transfer(all(off(1) + 1:off(1) + cells(1), &
          off(2) + 1:off(2) + cells(2), off(3) + 1:off(3) + cells(3)), 0_c_int64_t, size(mine)))) then
        print '(a,i0,a,a)', 'rank ', world_rank, ': box differs in ', trim(fields(f))
        bad = 1
     end if
  end do
  if (sp%cycle /= ss%cycle .or. transfer(sp%mass, 0_c_int64_t) /= transfer(ss%mass, 0_c_int64_t) .or. &
       transfer(sp%total_energy, 0_c_int64_t) /= transfer(ss%total_energy, 0_c_int64_t)) then
     print '(a,i0,a)', 'rank ', world_rank, ': totals differ'
     bad = 1
  end if
  call cel_sim_destroy(par)
  call cel_sim_destroy(ser)
  if (c_associated(par) .or. c_associated(ser)) bad = 1

  ! MPI is still the host's
  call MPI_Allreduce(bad, any_bad, 1, MPI_INTEGER, MPI_MAX, MPI_COMM_WORLD, ierr)
  call MPI_Comm_free(comm, ierr)
  if (any_bad == 0) print '(a,i0,a,i0,a,i0,a,3(i0,1x),a,i0,a)', 'rank ', world_rank, '/', world_size, &
       ' ok (group ', group, ': box ', cells, 'of ', ranks, ' ranks)'
  call MPI_Finalize(ierr)
  if (any_bad /= 0) stop 1
contains
  subroutine describe(sim)
    type(c_ptr), intent(in) :: sim
    integer(c_int32_t) :: gas, d
    do d = 0, 2
       call check(cel_grid_set_uniform(sim, d, 0d0, 1d0, int(n, c_int64_t)), 'grid')
    end do
    call check(cel_material_add_ideal_gas(sim, 'gas', 1.4d0, gas), 'material')
    call check(cel_region_fill_all(sim, gas, 1d0, 1d-3, [0d0, 0d0, 0d0]), 'fill')
    call check(cel_region_deposit_energy(sim, [0d0, 0d0, 0d0], 0.2d0, energy), 'deposit')
    call check(cel_sim_initialize(sim), 'initialize')
  end subroutine

  subroutine check(status, what)
    integer(c_int32_t), intent(in) :: status
    character(len=*), intent(in) :: what
    integer :: e
    if (status /= CEL_OK) then
       print '(a,a,i0,a,a)', what, ' failed: ', status, ' ', cel_last_error()
       call MPI_Abort(MPI_COMM_WORLD, 1, e)
    end if
  end subroutine
end program fortran_mpi_host
