# pcm replicas. Each is stateless: a job lives on one stream, its files in an emptyDir.
# Memory: pcm-net serve --memory-limit (default 2G) is shared by its --max-jobs jobs, each of
# which cuts a cloud larger than its share into tiles in the emptyDir; the pod's limit is that plus
# headroom for the process (2.5 GiB). Change them together.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: pcm
  labels:
    app.kubernetes.io/name: pcm
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: pcm
  template:
    metadata:
      labels:
        app.kubernetes.io/name: pcm
    spec:
      terminationGracePeriodSeconds: 45  # longer than --drain-timeout
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
      containers:
        - name: pcm
          image: pcm:latest
          imagePullPolicy: IfNotPresent
          args:
            - --listen=0.0.0.0:50051
            - --max-jobs=2
            - --max-points-per-job=20000000
            - --drain-timeout=30
            - --work-dir=/var/lib/pcm/work
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              memory: 2560Mi
          readinessProbe:
            grpc:
              port: 50051
              service: pcm.v1.PointCloudService
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 5
            periodSeconds: 10
            failureThreshold: 3
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: work
              mountPath: /var/lib/pcm/work
      volumes:
        - name: work
          emptyDir:
            sizeLimit: 1Gi
