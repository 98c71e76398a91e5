! Sedov point blast through the cel3d Fortran module: gamma 1.4, rho 1, E = 0.851072 in the full
! sphere, run as an octant of [0, 1.2]^3 with n^3 cells (argument 1, default 32) and symmetry
! planes, to t = 1 (exact shock radius 1). Checks mass (1e-12, round-off) and total energy (0.5%)
! conservation and the shock radius along the x axis from the half-height of the density jump,
! within 2 cells (the half-height of a shock smeared over ~3 cells is uncertain by that much).
! Half way the run is checkpointed, the handle destroyed and the run restarted from the file.
program sedov
  use, intrinsic :: iso_c_binding
  use cel3d
  implicit none
  type(c_ptr) :: sim
  type(cel_summary) :: s0, s1
  type(cel_dt_limit) :: lim
  integer(c_int32_t) :: st, gas
  integer(c_int64_t) :: shape(3), n
  integer :: d, i, ipk
  real(c_double), allocatable :: rho(:, :, :)
  real(c_double), pointer :: view(:, :, :)
  real(c_double) :: h, half, r_shock, x0, x1
  character(len=16) :: arg

  n = 32
  if (command_argument_count() >= 1) then
     call get_command_argument(1, arg)
     read(arg, *) n
  end if
  h = 1.2d0 / n
  st = cel_sim_create(sim, threads=0)
  call check(st, 'cel_sim_create')
  do d = 0, 2
     call check(cel_grid_set_uniform(sim, int(d, c_int32_t), 0d0, 1.2d0, n), 'grid')
  end do
  call check(cel_material_add_ideal_gas(sim, 'gas', 1.4d0, gas), 'material')
  call check(cel_region_fill_all(sim, gas, 1d0, 0d0, [0d0, 0d0, 0d0]), 'fill')
  call check(cel_region_deposit_energy(sim, [0d0, 0d0, 0d0], 0d0, 0.851072d0 / 8), 'deposit')
  call check(cel_sim_initialize(sim), 'initialize')
  call check(cel_sim_summary(sim, s0), 'summary')
  ! half way: checkpoint, drop the handle, continue from the file (bit for bit, tests/checkpoint.rs)
  call check(cel_sim_advance_to(sim, 0.5d0, c_null_funptr, c_null_ptr), 'advance_to')
  call check(cel_sim_checkpoint(sim, 'sedov_fortran.cel3d'), 'checkpoint')
  call cel_sim_destroy(sim)
  call check(cel_sim_restart('sedov_fortran.cel3d', sim, threads=0), 'restart')
  open(newunit=i, file='sedov_fortran.cel3d', status='old')
  close(i, status='delete')
  call check(cel_sim_advance_to(sim, 1d0, c_null_funptr, c_null_ptr), 'advance_to')
  call check(cel_sim_summary(sim, s1), 'summary')
  ! the cell that sets the next step: inside the grid, with a positive step and sound speed
  call check(cel_sim_dt_limit(sim, lim), 'dt_limit')
  if (any(lim%cell < 0) .or. any(lim%cell >= n) .or. lim%axis < 0 .or. lim%axis > 2) stop 9
  if (.not. (lim%step > 0 .and. lim%sound_speed > 0)) stop 10
  call check(cel_field_shape(sim, 'density', shape), 'field_shape')
  allocate(rho(shape(1), shape(2), shape(3)))
  call check(cel_field_read(sim, 'density', rho), 'field_read')
  ! the same field through a zero-copy view must hold the same values
  call check(cel_field_view_f(sim, 'density', view), 'field_view')
  if (size(view, 1) /= size(rho, 1) .or. size(view, 2) /= size(rho, 2) .or. size(view, 3) /= size(rho, 3)) stop 7
  if (any(view /= rho)) stop 8

  ! half-height of the jump along the first row of cells (x axis), outward from the peak
  ipk = maxloc(rho(:, 1, 1), 1)
  half = 0.5d0 * (rho(ipk, 1, 1) + 1d0)
  r_shock = -1
  do i = ipk, int(n) - 1
     if (rho(i, 1, 1) >= half .and. rho(i + 1, 1, 1) < half) then
        x0 = (i - 0.5d0) * h
        x1 = (i + 0.5d0) * h
        r_shock = x0 + (rho(i, 1, 1) - half) / (rho(i, 1, 1) - rho(i + 1, 1, 1)) * (x1 - x0)
        exit
     end if
  end do
  print '(a,i0,a,i0,a,f7.4,a,f6.3,a,es10.2,a,es10.2)', 'sedov ', n, '^3, ', s1%cycle, ' cycles: shock radius ', &
       r_shock, ', peak density ', maxval(rho), ', mass error ', s1%mass_error, ', energy error ', s1%energy_error
  call cel_sim_destroy(sim)
  if (c_associated(sim)) stop 3
  if (abs(s1%mass_error) > 1d-12) stop 4
  if (abs(s1%energy_error) > 5d-3) stop 5
  if (abs(r_shock - 1d0) > 2 * h) stop 6
  ! every face is a symmetry plane: nothing crosses, so the balances are the plain changes (this
  ! also checks that the Fortran type matches cel_summary's layout to its last field)
  if (s1%mass_in /= 0 .or. any(s1%momentum_in /= 0) .or. s1%energy_in /= 0 .or. s1%energy_absorbed /= 0) stop 11
  if (s1%mass_balance_error /= s1%mass_error .or. s1%energy_balance_error /= s1%energy_error) stop 12
contains
  subroutine check(status, what)
    integer(c_int32_t), intent(in) :: status
    character(len=*), intent(in) :: what
    if (status /= CEL_OK) then
       print '(a,a,i0,a,a)', what, ' failed: ', status, ' ', cel_last_error()
       stop 1
     end if
  end subroutine
end program sedov
