; a spare tyre that can only be loaded at the start: once the car has left, the spare (and the
; atoms only loading reads) are dead, so states that differ in them share one partial rule
(define (domain spare)
  (:requirements :strips :non-deterministic :negative-preconditions)
  (:predicates (at0) (at1) (at2) (spare0) (hasspare) (flat))
  (:action load :parameters () :precondition (and (at0) (spare0)) :effect (and (hasspare) (not (spare0))))
  (:action drive01 :parameters () :precondition (and (at0) (not (flat)))
    :effect (oneof (and (at1) (not (at0))) (and (at1) (not (at0)) (flat))))
  (:action drive12 :parameters () :precondition (and (at1) (not (flat))) :effect (and (at2) (not (at1))))
  (:action change :parameters () :precondition (and (flat) (hasspare)) :effect (and (not (flat)) (not (hasspare)))))
